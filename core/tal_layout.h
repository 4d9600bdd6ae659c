// tal's array layout of a capture (github.com/diegoroyo/tal, tal/io/capture_data.py): H's shape and
// H_format, the shapes of the wall-point arrays, and tal's rules that give a ScanGeometry from them. One
// place for the native file (tal_io.cpp) and the Python module (numpy arrays in tal's layout).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/scan_geometry.h"
#include "core/status.h"

namespace umbra {

// tal.enums.HFormat, values as tal defines them.
enum class TalHFormat { kUnknown = 0, kTSxSy = 1, kTLxLySxSy = 2, kTSi = 3, kTLiSi = 4 };

// H's rank for a format (T first), -1 for kUnknown.
int TalHRank(TalHFormat format);
// What tal assumes without an H_format: rank 3 (T, Sx, Sy), 5 (T, Lx, Ly, Sx, Sy), 2 (T, Si).
TalHFormat TalHFormatOfRank(size_t rank);

struct TalShape {
  TalHFormat h_format = TalHFormat::kTSxSy;
  std::vector<size_t> h_dims;        // H's shape after T
  std::vector<size_t> sensor_shape;  // sensor_grid_xyz's shape without the trailing 3
  std::vector<size_t> laser_shape;
};

// How `g` is laid out in tal's arrays. Confocal and pair scans whose laser and sensor grids are equal and
// hold every point keep the grid (T, Sx, Sy); a pair scan without a laser grid (0 x 0) is a (T, Si) list.
TalShape TalShapeOf(const ScanGeometry& g);

// Reports a problem with one of tal's arrays ("sensor_grid_xyz", ...) as the caller words its errors.
using TalArrayError = std::function<Status(const std::string& array, const std::string& problem)>;

// tal's rules: the geometry of an H of `h_format` whose shape after T is `h_dims`, with these wall points
// (normals +z). T_Sx_Sy: one laser point is a single-laser grid, laser points numpy.allclose to the sensor
// points confocal, as many others pairs; T_Si: a sensor list (one laser) or pairs (a list: laser grid 0 x 0);
// T_Lx_Ly_Sx_Sy and T_Li_Si: every laser with every sensor. `stored` (Umbra's own record of the layout)
// replaces the inference.
Result<ScanGeometry> GeometryFromTal(TalHFormat h_format, const std::vector<size_t>& h_dims,
                                     std::vector<Eigen::Vector3d> sensor_points,
                                     std::vector<Eigen::Vector3d> laser_points,
                                     std::optional<ScanLayout> stored, const TalArrayError& error);

}  // namespace umbra
