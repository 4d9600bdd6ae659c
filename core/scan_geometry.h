// ScanGeometry: where on the relay wall the laser and the sensor look, and which (laser, sensor) pairs were
// measured. Wall frame: the relay wall is z = 0 with normal +z, the hidden scene at z > 0 (DESIGN.md 2).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/status.h"

namespace umbra {

struct GridSize {
  int nx = 0;
  int ny = 0;
  int count() const { return nx * ny; }
  bool operator==(const GridSize&) const = default;
};

// How the measurements are organised and which tal `H_format` each is written as.
enum class ScanLayout {
  kConfocalGrid,      // laser point == sensor point over an Sx x Sy grid   (tal T_Sx_Sy, confocal)
  kSingleLaserGrid,   // one laser point, an Sx x Sy sensor grid            (tal T_Sx_Sy)
  kLaserSensorGrids,  // every laser of Lx x Ly with every sensor of Sx x Sy (tal T_Lx_Ly_Sx_Sy)
  kSensorList,        // one laser point, a list of sensor points           (tal T_Si)
  kPairList,          // arbitrary (laser_i, sensor_i) pairs: tal T_Sx_Sy when laser and sensor grids
                      // are equal and fill all points, else T_Si with (N, 3) lists (tal T_Li_Si is every
                      // laser x every sensor, not pairs)
};

const char* ScanLayoutName(ScanLayout layout);

// Indices into laser_points / sensor_points of one measurement.
struct MeasurementPair {
  int laser = 0;
  int sensor = 0;
};

struct ScanGeometry {
  ScanLayout layout = ScanLayout::kConfocalGrid;
  // Grid dimensions where the layout is a grid. Grid points are stored x-major: index = ix * ny + iy,
  // the order of tal's (X, Y, 3) `*_grid_xyz` arrays.
  GridSize laser_grid;
  GridSize sensor_grid;
  std::vector<Eigen::Vector3d> laser_points;   // wall points the laser hits (metres)
  std::vector<Eigen::Vector3d> laser_normals;  // wall normals there (unit)
  std::vector<Eigen::Vector3d> sensor_points;  // wall points the sensor looks at
  std::vector<Eigen::Vector3d> sensor_normals;
  // Where the laser and the SPAD sit (for the first and last legs when the time axis includes them).
  Eigen::Vector3d laser_origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d sensor_origin = Eigen::Vector3d::Zero();

  int num_measurements() const;
  MeasurementPair pair(int measurement) const;
  bool is_confocal() const { return layout == ScanLayout::kConfocalGrid; }
  // The two wall legs of a measurement (metres): laser origin to its laser point plus sensor point to the
  // sensor origin, the path a time axis with `includes_wall_legs` counts beyond the hidden scene.
  double WallLegsLength(int measurement) const;

  // A planar confocal grid on z = 0: `--grid NxM --wall-size S` puts point centres at
  // -S/2 + (i + 0.5) S/N along x (and M along y), cell centres like pixels (DESIGN.md section 6).
  static ScanGeometry ConfocalGrid(GridSize grid, double wall_size_m);
  // Every laser point of one planar grid with every sensor point of another (non-confocal).
  static ScanGeometry LaserSensorGrids(GridSize laser_grid, double laser_wall_size_m, GridSize sensor_grid,
                                       double sensor_wall_size_m);
  // One laser point with an Sx x Sy planar sensor grid.
  static ScanGeometry SingleLaserGrid(const Eigen::Vector3d& laser_point, GridSize sensor_grid,
                                      double wall_size_m);

  // Checks sizes agree with the layout and normals are unit length.
  Status Validate() const;
};

// Cell-centre coordinates of a planar grid of `n` cells over [-size/2, size/2].
double GridCentre(int i, int n, double size_m);
// Points of an nx x ny planar grid on z = 0, x-major.
std::vector<Eigen::Vector3d> PlanarGridPoints(GridSize grid, double wall_size_m);

}  // namespace umbra
