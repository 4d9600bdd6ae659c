// The raw galvo-scanned non-confocal capture of hy520484/general-NLOS (exprimental_data/20240527/tuan):
// data_tuan.mat `counts` int32 [16384][1024] whose rows 0..4095 are a 64 x 64 serpentine scan at 32 ps,
// laserpoints.mat / detectpoints.mat [64][64][3] wall points (metres), v_laser.mat / v_detect.mat
// `XY_real2` [2][4096] galvo voltages per scan step, peak1.mat / peak2.mat [64][64] direct-return bins.
//
// Layout decision (docs/formats.md): both galvos move together, so scan step k measures ONE pair
// (laser point (i, j), detection point (i, j)) -- a pair list of 4096 pairs, not a laser x sensor grid.
// The source's own processing (gn_data.py) maps step k to row i = k / 64 and column j = k % 64, reversed
// on odd rows (serpentine). Column j runs along +x and row i along -y, so Umbra stores measurement
// m = ix * 64 + iy with ix = j, iy = 63 - i (x-major, x and y increasing) and records the scan order.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "core/internal/capture_readers.h"
#include "core/mat_file.h"
#include "core/units.h"

namespace umbra::internal {

namespace {

constexpr int kSide = 64;               // scan points per row and per column
constexpr int kPoints = kSide * kSide;  // rows of `counts` that hold the scan
constexpr double kBinWidthPs = 32.0;    // TDC bins (gn_data.py / voltage2coor*.py: timeRes = 32e-12)
constexpr int kDeltaPBins = 436;        // voltage2coor*.py: distance = (p + delta_p) * timeRes * c / 2

Result<MatArray> ReadSibling(const std::filesystem::path& folder, const char* file, const char* var,
                             std::vector<size_t> dims) {
  const std::string path = (folder / file).string();
  UMBRA_ASSIGN_OR_RETURN(MatArray a, ReadMatArray(path, var));
  if (a.dims != dims) {
    std::string want, got;
    for (size_t d : dims) want += (want.empty() ? "" : "x") + std::to_string(d);
    for (size_t d : a.dims) got += (got.empty() ? "" : "x") + std::to_string(d);
    return FormatError(fmt::format("{}: variable '{}': expected {}, got {}", path, var, want, got));
  }
  for (double v : a.values)
    if (!std::isfinite(v))
      return FormatError(fmt::format("{}: variable '{}' holds a value that is not finite", path, var));
  return a;
}

// Measurement index of grid row i (along -y) and column j (along +x).
int Measurement(int i, int j) { return j * kSide + (kSide - 1 - i); }

}  // namespace

Result<Capture> ReadGalvoCapture(const std::string& folder_path, const std::string& counts_file,
                                 const CaptureReadOptions& options) {
  const std::filesystem::path folder(folder_path);
  UMBRA_ASSIGN_OR_RETURN(MatArray counts, ReadMatArray(counts_file, "counts"));
  if (counts.dims.size() != 2 || counts.dims[0] < static_cast<size_t>(kPoints) || counts.dims[1] == 0)
    return FormatError(fmt::format("{}: variable 'counts': expected [>= {}][bins], got {} dimensions",
                                   counts_file, kPoints, counts.dims.size()));
  const size_t rows = counts.dims[0], bins = counts.dims[1];
  UMBRA_ASSIGN_OR_RETURN(MatArray lp,
                         ReadSibling(folder, "laserpoints.mat", "laserpoints", {kSide, kSide, 3}));
  UMBRA_ASSIGN_OR_RETURN(MatArray dp,
                         ReadSibling(folder, "detectpoints.mat", "detectpoints", {kSide, kSide, 3}));
  UMBRA_ASSIGN_OR_RETURN(MatArray vl, ReadSibling(folder, "v_laser.mat", "XY_real2", {2, kPoints}));
  UMBRA_ASSIGN_OR_RETURN(MatArray vd, ReadSibling(folder, "v_detect.mat", "XY_real2", {2, kPoints}));
  UMBRA_ASSIGN_OR_RETURN(MatArray p1, ReadSibling(folder, "peak1.mat", "peak1", {kSide, kSide}));
  UMBRA_ASSIGN_OR_RETURN(MatArray p2, ReadSibling(folder, "peak2.mat", "peak2", {kSide, kSide}));

  const double bin_width_ps = options.bin_width_ps > 0 ? options.bin_width_ps : kBinWidthPs;
  Capture c;
  ScanGeometry& g = c.geometry;
  g.layout = ScanLayout::kPairList;
  g.laser_grid = g.sensor_grid = {kSide, kSide};
  g.laser_points.resize(kPoints);
  g.sensor_points.resize(kPoints);
  g.laser_normals.assign(kPoints, Eigen::Vector3d::UnitZ());  // the wall frame of transformation.mat: z ~ 0
  g.sensor_normals.assign(kPoints, Eigen::Vector3d::UnitZ());
  for (int i = 0; i < kSide; ++i)
    for (int j = 0; j < kSide; ++j) {
      const int m = Measurement(i, j);
      g.laser_points[m] = Eigen::Vector3d(lp.at(i, j, 0), lp.at(i, j, 1), lp.at(i, j, 2));
      g.sensor_points[m] = Eigen::Vector3d(dp.at(i, j, 0), dp.at(i, j, 1), dp.at(i, j, 2));
    }
  // Both galvos sit at the origin of the galvo frame; transformation.mat maps it to the wall frame:
  // p_wall = R (p_galvo - new_ori).
  const std::string tpath = (folder / "transformation.mat").string();
  if (std::filesystem::exists(tpath)) {
    UMBRA_ASSIGN_OR_RETURN(MatArray ori, ReadSibling(folder, "transformation.mat", "new_ori", {1, 3}));
    UMBRA_ASSIGN_OR_RETURN(MatArray rot, ReadSibling(folder, "transformation.mat", "R", {3, 3}));
    Eigen::Matrix3d r;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) r(a, b) = rot.at(a, b);
    const Eigen::Vector3d o(ori.values[0], ori.values[1], ori.values[2]);
    g.laser_origin = g.sensor_origin = r * (-o);
  }

  // Raw time axis: bin b is a round trip of (b + delta_p) bins, wall legs included.
  c.time = TimeAxis{static_cast<int>(bins), PicosecondsToSeconds(bin_width_ps),
                    PicosecondsToSeconds(kDeltaPBins * bin_width_ps), true};
  c.raw_counts.assign(static_cast<size_t>(kPoints) * bins, 0);
  c.acquisition_order.resize(kPoints);
  for (int k = 0; k < kPoints; ++k) {
    const int i = k / kSide, jr = k % kSide;
    c.acquisition_order[k] = Measurement(i, (i % 2 == 1) ? kSide - 1 - jr : jr);
  }
  for (double v : counts.values)
    if (!(v >= 0 && v <= std::numeric_limits<std::uint32_t>::max() && v == std::floor(v)))
      return FormatError(fmt::format("{}: variable 'counts' holds {}, expected counts", counts_file, v));
  // `counts` is column-major: row k, bin b at k + rows * b.
  ForEachTiled(bins, kPoints, [&](size_t b, size_t k) {
    c.raw_counts[static_cast<size_t>(c.acquisition_order[k]) * bins + b] =
        static_cast<std::uint32_t>(counts.values[k + rows * b]);
  });
  double ignored_counts = 0;
  for (size_t b = 0; b < bins; ++b)
    for (size_t k = kPoints; k < rows; ++k) ignored_counts += counts.values[k + rows * b];
  c.HistogramsFromRawCounts();

  // Galvo voltages per measurement (X, Y) and the direct-return peak bins, all in measurement order.
  auto per_step = [&](const MatArray& v) {
    AuxiliaryArray a{{static_cast<size_t>(kPoints), 2}, std::vector<double>(2 * kPoints)};
    for (int k = 0; k < kPoints; ++k)
      for (int axis = 0; axis < 2; ++axis) a.values[2 * c.acquisition_order[k] + axis] = v.at(axis, k);
    return a;
  };
  auto per_point = [&](const MatArray& v) {
    AuxiliaryArray a{{static_cast<size_t>(kPoints)}, std::vector<double>(kPoints)};
    for (int i = 0; i < kSide; ++i)
      for (int j = 0; j < kSide; ++j) a.values[Measurement(i, j)] = v.at(i, j);
    return a;
  };
  c.auxiliary["galvo_voltage_laser_V"] = per_step(vl);
  c.auxiliary["galvo_voltage_detect_V"] = per_step(vd);
  c.auxiliary["peak1_bin"] = per_point(p1);
  c.auxiliary["peak2_bin"] = per_point(p2);

  c.provenance = {
      {"source_file", counts_file},
      {"source_format", "galvo_nonconfocal_mat"},
      {"source_folder", folder_path},
      {"scan", "64x64 serpentine, step k -> row k/64, column k%64 reversed on odd rows"},
      {"order", "serpentine"},
      {"bin_width_ps", bin_width_ps},
      {"t_start_bins", kDeltaPBins},
      {"t_start_source", "voltage2coor*.py delta_p = 436 bins (absolute distance calibration)"},
      {"rows_in_file", rows},
      {"rows_ignored", rows - kPoints},
      {"counts_in_ignored_rows", ignored_counts},
      {"auxiliary",
       {{"galvo_voltage_laser_V", "v_laser.mat XY_real2 per measurement: [m][0] = X, [m][1] = Y volts"},
        {"galvo_voltage_detect_V", "v_detect.mat XY_real2 per measurement"},
        {"peak1_bin", "peak1.mat: direct-return bin of the laser-path calibration scan"},
        {"peak2_bin", "peak2.mat: direct-return bin of the detection-path calibration scan"}}}};
  return c;
}

}  // namespace umbra::internal
