#include "calibration/galvo_recording.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "core/mat_file.h"
#include "core/median.h"
#include "core/units.h"

namespace umbra::calibration {

namespace {

constexpr int kSide = 64, kSteps = kSide * kSide;
constexpr double kBinWidthPs = 32.0;  // as core/galvo_io.cpp (the lab's timeRes)
constexpr int kStartBins = 436;       // the lab's delta_p: the axis starts 436 bins after time zero
constexpr double kMinCounts = 10;     // a direct return with fewer counts (above the floor) is not timed

// The capture's measurement of scan step k (core/galvo_io.cpp: serpentine rows, m = column * 64 + 63 - row).
int MeasurementOfStep(int k) {
  const int i = k / kSide, jr = k % kSide, j = (i % 2 == 1) ? kSide - 1 - jr : jr;
  return j * kSide + (kSide - 1 - i);
}

Result<MatArray> Read(const std::filesystem::path& folder, const char* file, const char* var) {
  const std::string path = (folder / file).string();
  if (!std::filesystem::exists(path))
    return NotFoundError(
        fmt::format("{}: missing; --kind galvo needs a galvo folder with data_laser.mat, "
                    "data_detect.mat, v_laser.mat and v_detect.mat",
                    path));
  return ReadMatArray(path, var);
}

Result<GalvoPathScan> ReadPath(const std::filesystem::path& folder, const std::string& what,
                               const char* lab_file, const char* lab_var) {
  GalvoPathScan s;
  s.what = what;
  const std::string data_file = "data_" + what + ".mat", volts_file = "v_" + what + ".mat";
  UMBRA_ASSIGN_OR_RETURN(const MatArray counts, Read(folder, data_file.c_str(), "counts"));
  UMBRA_ASSIGN_OR_RETURN(const MatArray volts, Read(folder, volts_file.c_str(), "XY_real2"));
  if (counts.dims.size() != 2 || counts.dims[0] < static_cast<size_t>(kSteps) || counts.dims[1] < 8)
    return FormatError(
        fmt::format("{}: 'counts' must be [>= {}][bins]", (folder / data_file).string(), kSteps));
  if (volts.dims != std::vector<size_t>{2, static_cast<size_t>(kSteps)})
    return FormatError(fmt::format("{}: 'XY_real2' must be [2][{}]", (folder / volts_file).string(), kSteps));
  const size_t rows = counts.dims[0], bins = counts.dims[1];
  std::vector<double> h(bins);
  for (int k = 0; k < kSteps; ++k) {
    for (size_t b = 0; b < bins; ++b) h[b] = counts.values[k + rows * b];
    const double centroid = DirectReturnCentroid(h).bins;
    s.times_ps.push_back(std::isnan(centroid) ? centroid : (kStartBins + centroid) * kBinWidthPs);
    s.volts.emplace_back(volts.at(0, k), volts.at(1, k));
    s.measurement.push_back(MeasurementOfStep(k));
  }
  const auto timed =
      std::count_if(s.times_ps.begin(), s.times_ps.end(), [](double t) { return !std::isnan(t); });
  if (timed < kSteps / 2)
    return InvalidArgumentError(fmt::format(
        "{}: only {} of {} scan steps have a direct return of >= {} counts; record the calibration scan "
        "longer",
        (folder / data_file).string(), timed, kSteps, kMinCounts));
  if (std::filesystem::exists(folder / lab_file)) {
    UMBRA_ASSIGN_OR_RETURN(const MatArray lab, ReadMatArray((folder / lab_file).string(), lab_var));
    if (lab.dims != std::vector<size_t>{kSide, kSide, 3})
      return FormatError(fmt::format("{}: '{}' must be [64][64][3]", (folder / lab_file).string(), lab_var));
    for (int k = 0; k < kSteps; ++k) {
      const int i = k / kSide, jr = k % kSide, j = (i % 2 == 1) ? kSide - 1 - jr : jr;
      s.lab_points.emplace_back(lab.at(i, j, 0), lab.at(i, j, 1), lab.at(i, j, 2));
    }
  }
  return s;
}

}  // namespace

DirectReturnTime DirectReturnCentroid(std::span<const double> h) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const int bins = static_cast<int>(h.size());
  if (bins == 0) return {kNaN, kNaN};
  const int peak = static_cast<int>(std::max_element(h.begin(), h.end()) - h.begin());
  const double floor = Median(h);
  const int from = std::max(0, peak - 2), to = std::min(bins - 1, peak + 2);
  double sum = 0, moment = 0;
  for (int b = from; b <= to; ++b) {
    const double c = std::max(0.0, h[b] - floor);
    sum += c, moment += c * (b + 0.5);
  }
  if (!(sum >= kMinCounts)) return {kNaN, kNaN};
  const double centre = moment / sum;
  double variance = 0;  // of the centroid: each bin's count Poisson
  for (int b = from; b <= to; ++b)
    if (h[b] > floor) variance += h[b] * (b + 0.5 - centre) * (b + 0.5 - centre);
  return {centre, std::sqrt(variance) / sum};
}

Result<GalvoCalibrationScans> ReadGalvoCalibrationScans(const std::string& folder_path) {
  const std::filesystem::path folder(folder_path);
  if (!std::filesystem::is_directory(folder))
    return InvalidArgumentError(folder_path + ": --kind galvo needs the galvo folder (data_laser.mat, ...)");
  GalvoCalibrationScans g;
  g.bin_width_ps = kBinWidthPs;
  UMBRA_ASSIGN_OR_RETURN(g.laser, ReadPath(folder, "laser", "laserpoints.mat", "laserpoints"));
  UMBRA_ASSIGN_OR_RETURN(g.detect, ReadPath(folder, "detect", "detectpoints.mat", "detectpoints"));
  // The galvo sits at the galvo frame's origin: p_wall = R (p_galvo - new_ori) (core/galvo_io.cpp); the
  // wall lies along the galvo frame's -z (new_ori, the wall's origin there, has z < 0).
  if (std::filesystem::exists(folder / "transformation.mat")) {
    UMBRA_ASSIGN_OR_RETURN(const MatArray ori, Read(folder, "transformation.mat", "new_ori"));
    UMBRA_ASSIGN_OR_RETURN(const MatArray rot, Read(folder, "transformation.mat", "R"));
    if (ori.numel() != 3 || rot.dims != std::vector<size_t>{3, 3})
      return FormatError(folder_path + "/transformation.mat: expected new_ori [1][3] and R [3][3]");
    Eigen::Matrix3d r;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) r(a, b) = rot.at(a, b);
    g.galvo_position = r * -Eigen::Vector3d(ori.values[0], ori.values[1], ori.values[2]);
    g.orientation = r * Eigen::Vector3d(1, 1, -1).asDiagonal();
  }
  return g;
}

}  // namespace umbra::calibration
