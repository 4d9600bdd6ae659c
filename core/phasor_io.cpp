// The phasor-field .mat of Liu et al., "Non-line-of-sight imaging using phasor-field virtual wave optics",
// Nature 572 (2019): a struct `dataset` with `data` (time x points, any axis order with one axis of `t`
// bins), `t` (bin count, or the time samples), `deltat`, `t0`, `laserPos` / `laserNorm` (the scanned wall
// points), `cameraPos` / `cameraNormal` (the one SPAD spot), optional `laserOrigin` / `cameraOrigin`.
//
// As tal does (tal/io/format.py), laser and camera swap roles by Helmholtz reciprocity so the capture is one
// "laser" point (the SPAD spot) with a list of "sensor" points (the scanned laser spots); the provenance
// records the swap. Lengths are in metres or centimetres depending on the file: `length_unit` chooses, or
// a wall with coordinates beyond 10 units is taken to be in centimetres. `deltat` / `t0` are optical path
// lengths in the same unit, unless `deltat` < 1e-9, which can only be seconds.
#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "core/internal/capture_readers.h"
#include "core/mat_file.h"

namespace umbra::internal {

namespace {

Result<std::vector<Eigen::Vector3d>> Points(const std::string& path, const MatArray& a, const char* name,
                                            double scale) {
  // [N][3] or [3][N].
  if (a.dims.size() != 2 || (a.dims[0] != 3 && a.dims[1] != 3))
    return FormatError(
        fmt::format("{}: field 'dataset.{}': expected [N][3] or [3][N] coordinates", path, name));
  const bool rows = a.dims[1] == 3;
  const size_t n = rows ? a.dims[0] : a.dims[1];
  std::vector<Eigen::Vector3d> p(n);
  for (size_t i = 0; i < n; ++i)
    for (size_t k = 0; k < 3; ++k) p[i][k] = scale * (rows ? a.at(i, k) : a.at(k, i));
  for (const auto& q : p)
    if (!q.allFinite())
      return FormatError(fmt::format("{}: field 'dataset.{}' holds a value that is not finite", path, name));
  return p;
}

Result<double> Scalar(const std::string& path, const char* field) {
  UMBRA_ASSIGN_OR_RETURN(MatArray a, ReadMatArray(path, std::string("dataset.") + field));
  if (a.numel() != 1)
    return FormatError(
        fmt::format("{}: field 'dataset.{}': expected one number, got {}", path, field, a.numel()));
  if (!std::isfinite(a.values[0]))
    return FormatError(fmt::format("{}: field 'dataset.{}' is not finite", path, field));
  return a.values[0];
}

Result<std::vector<Eigen::Vector3d>> Normals(const std::string& path, const char* field, size_t count) {
  auto a = ReadMatArray(path, std::string("dataset.") + field);
  if (!a.ok()) {
    if (a.status().code() == StatusCode::kNotFound)
      return std::vector<Eigen::Vector3d>(count, Eigen::Vector3d::UnitZ());
    return a.status();
  }
  UMBRA_ASSIGN_OR_RETURN(std::vector<Eigen::Vector3d> n, Points(path, *a, field, 1.0));
  if (n.size() == 1) n.assign(count, n[0]);
  if (n.size() != count)
    return FormatError(
        fmt::format("{}: field 'dataset.{}': {} normals for {} points", path, field, n.size(), count));
  for (auto& v : n) {
    if (!(v.norm() > 0))
      return FormatError(fmt::format("{}: field 'dataset.{}' holds a zero normal", path, field));
    v.normalize();
  }
  return n;
}

}  // namespace

Result<Capture> ReadPhasorCapture(const std::string& path, const CaptureReadOptions& options) {
  UMBRA_ASSIGN_OR_RETURN(MatArray data, ReadMatArray(path, "dataset.data"));
  UMBRA_ASSIGN_OR_RETURN(MatArray laser_pos, ReadMatArray(path, "dataset.laserPos"));
  UMBRA_ASSIGN_OR_RETURN(MatArray camera_pos, ReadMatArray(path, "dataset.cameraPos"));
  UMBRA_ASSIGN_OR_RETURN(double deltat, Scalar(path, "deltat"));
  double t0 = 0;
  {
    auto t0r = Scalar(path, "t0");
    if (t0r.ok())
      t0 = *t0r;
    else if (t0r.status().code() != StatusCode::kNotFound)
      return t0r.status();
  }
  if (!(deltat > 0))
    return FormatError(fmt::format("{}: field 'dataset.deltat' must be positive, got {}", path, deltat));

  // Units.
  UMBRA_ASSIGN_OR_RETURN(std::vector<Eigen::Vector3d> wall, Points(path, laser_pos, "laserPos", 1.0));
  UMBRA_ASSIGN_OR_RETURN(std::vector<Eigen::Vector3d> spad, Points(path, camera_pos, "cameraPos", 1.0));
  if (spad.size() != 1)
    return FormatError(
        fmt::format("{}: field 'dataset.cameraPos': expected one SPAD point, got {}", path, spad.size()));
  std::string unit = options.length_unit;
  double extent = 0;
  for (const auto& p : wall) extent = std::max(extent, p.cwiseAbs().maxCoeff());
  extent = std::max(extent, spad[0].cwiseAbs().maxCoeff());
  const bool detected = unit.empty();
  if (detected) unit = extent > 10.0 ? "cm" : "m";
  const double scale = unit == "cm" ? 0.01 : 1.0;
  for (auto& p : wall) p *= scale;
  spad[0] *= scale;
  const bool seconds = deltat < 1e-9;

  // Time axis: the axis of `data` with `t` entries.
  size_t nt = 0;
  {
    auto t = ReadMatArray(path, "dataset.t");
    if (t.ok() && t->numel() == 1) {
      const double n = t->values[0];
      if (!(n >= 1 && n <= std::numeric_limits<int>::max() && n == std::floor(n)))
        return FormatError(
            fmt::format("{}: variable 'dataset.t' holds {}, expected a number of bins", path, n));
      nt = static_cast<size_t>(n);
    } else if (t.ok()) {
      nt = t->numel();
    } else if (t.status().code() != StatusCode::kNotFound)
      return t.status();
  }
  const size_t npoints = wall.size();
  size_t time_axis = data.dims.size();
  for (size_t k = 0; k < data.dims.size(); ++k)
    if ((nt > 0 && data.dims[k] == nt) || (nt == 0 && data.numel() == data.dims[k] * npoints)) {
      time_axis = k;
      break;
    }
  if (time_axis == data.dims.size())
    return FormatError(fmt::format("{}: field 'dataset.data': no axis of {} time bins", path, nt));
  const size_t bins = data.dims[time_axis];
  if (bins == 0 || data.numel() != bins * npoints)
    return FormatError(fmt::format("{}: field 'dataset.data': {} values, expected {} bins x {} laser points",
                                   path, data.numel(), bins, npoints));

  Capture c;
  ScanGeometry& g = c.geometry;
  g.layout = ScanLayout::kSensorList;  // reciprocity: scanned laser spots act as sensor points
  g.sensor_grid = {static_cast<int>(npoints), 1};
  g.laser_grid = {1, 1};
  g.sensor_points = wall;
  g.laser_points = spad;
  UMBRA_ASSIGN_OR_RETURN(g.sensor_normals, Normals(path, "laserNorm", npoints));
  UMBRA_ASSIGN_OR_RETURN(g.laser_normals, Normals(path, "cameraNormal", 1));
  for (auto [field, target] :
       {std::pair{"laserOrigin", &g.sensor_origin}, std::pair{"cameraOrigin", &g.laser_origin}}) {
    auto o = ReadMatArray(path, std::string("dataset.") + field);
    if (!o.ok()) {
      if (o.status().code() != StatusCode::kNotFound) return o.status();
      continue;
    }
    if (o->numel() != 3)
      return FormatError(fmt::format("{}: field 'dataset.{}': expected 3 coordinates", path, field));
    *target = scale * Eigen::Vector3d(o->values[0], o->values[1], o->values[2]);
  }
  c.time = seconds ? TimeAxis{static_cast<int>(bins), deltat, t0, true}
                   : TimeAxis::FromPath(static_cast<int>(bins), deltat * scale, t0 * scale, true);
  if (options.bin_width_ps > 0) c.time.bin_width_s = options.bin_width_ps * 1e-12;

  // Column-major: stride of the time axis and of the point index made of the other axes.
  size_t time_stride = 1;
  for (size_t k = 0; k < time_axis; ++k) time_stride *= data.dims[k];
  std::vector<double> values(npoints * bins);
  for (size_t flat = 0; flat < data.values.size(); ++flat) {
    const size_t t = (flat / time_stride) % bins;
    const size_t p = (flat % time_stride) + (flat / (time_stride * bins)) * time_stride;
    if (!std::isfinite(data.values[flat]))
      return FormatError(path + ": field 'dataset.data' holds a value that is not finite");
    values[p * bins + t] = data.values[flat];
  }
  SetCountsOrHistograms(c, values);
  c.provenance = {
      {"source_file", path},
      {"source_format", "phasor_field_mat"},
      {"length_unit", unit},
      {"length_unit_source", detected ? fmt::format("detected (largest coordinate {})", extent) : "option"},
      {"time_unit", seconds ? "s" : unit},
      {"laser_sensor_swapped", true}};
  return c;
}

}  // namespace umbra::internal
