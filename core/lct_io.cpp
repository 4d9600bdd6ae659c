// O'Toole, Lindell & Wetzstein, "Confocal non-line-of-sight imaging based on the light-cone transform",
// Nature 555 (2018): `rect_data` [N1][N2][T] and `width` (half the scanned side) in a .mat file.
//
// Axis decision (docs/formats.md): the reference code (cnlos_reconstruction.m) permutes rect_data to
// (t, dim2, dim1) and shows the front view with dim1 along the horizontal x axis and dim2 along the
// vertical y axis, image row 1 (dim2 index 1) at the top. Umbra therefore maps MATLAB dim1 -> x (index i
// -> x increasing) and dim2 -> y with y pointing up, i.e. dim2 index j -> y index N2-1-j.
#include <fmt/format.h>
#include <matio.h>

#include <cmath>

#include "core/atomic_file.h"
#include "core/internal/capture_readers.h"
#include "core/mat_file.h"
#include "core/units.h"

namespace umbra::internal {

namespace {
constexpr double kLctDefaultBinWidthPs = 4.0;  // PicoHarp 300 native bins of the 2018 captures
}  // namespace

Result<Capture> ReadLctCapture(const std::string& path, const CaptureReadOptions& options) {
  UMBRA_ASSIGN_OR_RETURN(MatArray data, ReadMatArray(path, "rect_data"));
  if (data.dims.size() != 3)
    return FormatError(fmt::format("{}: variable 'rect_data': expected [N][N][T] (3 dimensions), got {}",
                                   path, data.dims.size()));
  const size_t n1 = data.dims[0], n2 = data.dims[1], bins = data.dims[2];
  if (n1 == 0 || n2 == 0 || bins == 0) return FormatError(path + ": variable 'rect_data' is empty");
  UMBRA_ASSIGN_OR_RETURN(MatArray width, ReadMatArray(path, "width"));
  if (width.numel() != 1)
    return FormatError(fmt::format("{}: variable 'width': expected one number, got {}", path, width.numel()));
  const double half_side_m = width.values[0];
  if (!(half_side_m > 0) || !std::isfinite(half_side_m))
    return FormatError(fmt::format("{}: variable 'width' must be positive, got {}", path, half_side_m));
  for (double v : data.values)
    if (!std::isfinite(v))
      return FormatError(path + ": variable 'rect_data' holds a value that is not finite");

  const double bin_width_ps = options.bin_width_ps > 0 ? options.bin_width_ps : kLctDefaultBinWidthPs;
  const GridSize grid{static_cast<int>(n1), static_cast<int>(n2)};
  Capture c =
      Capture::Zeros(ScanGeometry::ConfocalGrid(grid, 2.0 * half_side_m),
                     TimeAxis{static_cast<int>(bins), PicosecondsToSeconds(bin_width_ps), 0.0, false});
  // Measurement m = ix * ny + iy holds rect_data(ix, ny-1-iy, :) (MATLAB column-major: dim1 fastest).
  std::vector<double> values(c.histograms.size());
  const size_t pixels = n1 * n2;
  ForEachTiled(bins, pixels, [&](size_t t, size_t p) {
    const size_t ix = p % n1, j = p / n1, m = ix * n2 + (n2 - 1 - j);
    values[m * bins + t] = data.values[p + pixels * t];
  });
  data.values = {};
  SetCountsOrHistograms(c, values);
  c.provenance = {
      {"source_file", path},
      {"source_format", "lct_mat"},
      {"mat_class", data.class_name},
      {"width_m", half_side_m},
      {"wall_size_m", 2.0 * half_side_m},
      {"bin_width_ps", bin_width_ps},
      {"bin_width_source", options.bin_width_ps > 0 ? "option" : "default (O'Toole 2018: 4 ps)"},
      {"axes", "MATLAB dim1 -> x (increasing), dim2 -> y (reversed: dim2 index 1 is the top, max y)"},
      {"rectified", true}};
  return c;
}

}  // namespace umbra::internal

namespace umbra {

Status WriteLctMat(const Capture& c, const std::string& path) {
  UMBRA_RETURN_IF_ERROR(c.Validate());
  const ScanGeometry& g = c.geometry;
  const int n1 = g.sensor_grid.nx, n2 = g.sensor_grid.ny;
  auto refuse = [&](const std::string& why) {
    return InvalidArgumentError(fmt::format("{}: the LCT .mat holds only {}", path, why));
  };
  if (!g.is_confocal()) return refuse("confocal grids");
  // The reader's wall: ConfocalGrid(grid, 2 * width), cell centres over [-width, width] on both axes.
  const double side = n1 > 1   ? (g.sensor_points.back().x() - g.sensor_points.front().x()) * n1 / (n1 - 1)
                      : n2 > 1 ? (g.sensor_points.back().y() - g.sensor_points.front().y()) * n2 / (n2 - 1)
                               : 0.0;
  if (!(side > 0)) return refuse("grids of more than one point");
  const std::vector<Eigen::Vector3d> planar = PlanarGridPoints(g.sensor_grid, side);
  for (size_t i = 0; i < planar.size(); ++i)
    if ((planar[i] - g.sensor_points[i]).norm() > 1e-9 * side)
      return refuse("square planar grids on z = 0 centred on the origin (as `umbra simulate --grid` makes)");
  if (c.time.start_s != 0.0 || c.time.includes_wall_legs)
    return refuse("time axes starting at 0 without the wall legs (rectified captures)");
  const size_t bins = static_cast<size_t>(c.time.bins), pixels = static_cast<size_t>(n1) * n2;
  // The reader's map inverted: rect_data(ix, j, t) (column-major) = measurement ix * n2 + (n2 - 1 - j).
  const bool counts = c.has_raw_counts();
  std::vector<std::uint32_t> raw(counts ? pixels * bins : 0);
  std::vector<double> real(counts ? 0 : pixels * bins);
  internal::ForEachTiled(bins, pixels, [&](size_t t, size_t p) {
    const size_t ix = p % n1, j = p / n1, m = ix * n2 + (n2 - 1 - j);
    if (counts)
      raw[p + pixels * t] = c.raw_counts[m * bins + t];
    else
      real[p + pixels * t] = c.histograms[m * bins + t];
  });
  return WriteFileAtomically(path, [&](const std::string& tmp) -> Status {
    mat_t* mat = Mat_CreateVer(tmp.c_str(), nullptr, MAT_FT_MAT5);
    if (!mat) return IoError(tmp + ": cannot create the .mat file");
    size_t dims[3] = {static_cast<size_t>(n1), static_cast<size_t>(n2), bins}, one[2] = {1, 1};
    double width = side / 2.0;
    matvar_t* data = counts ? Mat_VarCreate("rect_data", MAT_C_UINT32, MAT_T_UINT32, 3, dims, raw.data(), 0)
                            : Mat_VarCreate("rect_data", MAT_C_DOUBLE, MAT_T_DOUBLE, 3, dims, real.data(), 0);
    matvar_t* w = Mat_VarCreate("width", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, one, &width, 0);
    const bool ok = data && w && Mat_VarWrite(mat, data, MAT_COMPRESSION_ZLIB) == 0 &&
                    Mat_VarWrite(mat, w, MAT_COMPRESSION_NONE) == 0;
    Mat_VarFree(data);
    Mat_VarFree(w);
    const bool closed = Mat_Close(mat) == 0;
    if (!ok || !closed) return IoError(path + ": cannot write the .mat file (disk full?)");
    return Status::Ok();
  });
}

}  // namespace umbra
