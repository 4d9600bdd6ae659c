// The Zaragoza NLOS dataset HDF5 (Galindo et al. 2019, graphics.unizar.es/nlos_dataset), as read by tal
// (tal/io/format.py) and the dataset's own C++ loader: `data` with colour, time and bounce axes,
// `cameraGridPositions` / `laserGridPositions` / normals, `cameraPosition`, `laserPosition`, `deltaT` and
// `t0` in metres of optical path; time includes the laser->wall and wall->sensor legs.
//
// Axis order: files carry a root attribute "data order" ("row-major" or "column-major"); without it the
// order is guessed like tal. In row-major logical order `data` is (Sx, Sy, bounces, T, colours) for
// confocal captures and (Lx, Ly, Sx, Sy, bounces, T, colours) otherwise; column-major files (written by
// MATLAB) hold the same array with every axis reversed, and their grid arrays are (3, Y, X).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>

#include "core/internal/capture_readers.h"

namespace umbra::internal {

namespace {

struct Array {
  std::vector<double> values;
  std::vector<hsize_t> shape;  // logical (row-major) order
  bool column_major = false;
  // Offset of a logical multi-index.
  size_t Offset(const std::vector<size_t>& idx) const {
    size_t off = 0;
    if (column_major) {
      for (size_t k = idx.size(); k-- > 0;) off = off * shape[k] + idx[k];
    } else {
      for (size_t k = 0; k < idx.size(); ++k) off = off * shape[k] + idx[k];
    }
    return off;
  }
};

Result<Array> ReadArray(const h5::File& f, const std::string& name, bool column_major) {
  Array a;
  a.column_major = column_major;
  UMBRA_ASSIGN_OR_RETURN(a.values, f.Read<double>(name, &a.shape));
  if (column_major) std::reverse(a.shape.begin(), a.shape.end());
  return a;
}

// Grid points shaped (X, Y, 3) in logical order, or (N, 3); returns the points x-major and the grid.
Result<std::vector<Eigen::Vector3d>> ReadGrid(const h5::File& f, const std::string& name, bool column_major,
                                              size_t nx, size_t ny) {
  UMBRA_ASSIGN_OR_RETURN(Array a, ReadArray(f, name, column_major));
  if (a.shape.empty() || a.shape.back() != 3 || a.values.size() != nx * ny * 3)
    return f.Error(name, fmt::format("expected {} x {} points of 3 coordinates", nx, ny));
  std::vector<Eigen::Vector3d> pts(nx * ny);
  const bool flat = a.shape.size() == 2;
  for (size_t ix = 0; ix < nx; ++ix)
    for (size_t iy = 0; iy < ny; ++iy)
      for (size_t k = 0; k < 3; ++k)
        pts[ix * ny + iy][k] = flat ? a.values[a.Offset({ix * ny + iy, k})] : a.values[a.Offset({ix, iy, k})];
  for (const auto& p : pts)
    if (!p.allFinite()) return f.Error(name, "holds a coordinate that is not finite");
  return pts;
}

Result<Eigen::Vector3d> ReadVector3(const h5::File& f, const std::string& name) {
  UMBRA_ASSIGN_OR_RETURN(std::vector<double> v, f.Read<double>(name));
  if (v.size() != 3) return f.Error(name, fmt::format("expected 3 coordinates, got {}", v.size()));
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

Result<std::vector<Eigen::Vector3d>> NormalsOrWall(const h5::File& f, const std::string& name,
                                                   bool column_major, size_t nx, size_t ny) {
  if (!f.Has(name)) return std::vector<Eigen::Vector3d>(nx * ny, Eigen::Vector3d::UnitZ());
  UMBRA_ASSIGN_OR_RETURN(std::vector<Eigen::Vector3d> n, ReadGrid(f, name, column_major, nx, ny));
  for (auto& v : n) {
    if (!(v.norm() > 0)) return f.Error(name, "holds a zero normal");
    v.normalize();
  }
  return n;
}

}  // namespace

Result<Capture> ReadZaragozaCapture(const h5::File& f) {
  UMBRA_ASSIGN_OR_RETURN(h5::DatasetInfo info, f.Info("data"));
  if (info.type_class != H5T_FLOAT && info.type_class != H5T_INTEGER)
    return f.Error("data", "expected numbers");
  const size_t rank = info.shape.size();
  if (rank != 5 && rank != 7)
    return f.Error("data", fmt::format("expected rank 5 (confocal) or 7, got rank {}", rank));
  bool column_major;
  auto order = f.ReadStringAttribute("/", "data order");
  if (order.ok() && (*order == "row-major" || *order == "column-major")) {
    column_major = *order == "column-major";
  } else {
    // Guess from the grid (3, Y, X) vs (X, Y, 3), then from the colour axis (1 or 3 channels) that comes
    // first in column-major files.
    UMBRA_ASSIGN_OR_RETURN(h5::DatasetInfo grid, f.Info("cameraGridPositions"));
    const bool grid_first = !grid.shape.empty() && grid.shape.front() == 3;
    const bool grid_last = !grid.shape.empty() && grid.shape.back() == 3;
    const hsize_t first = info.shape.front(), last = info.shape.back();
    const bool colour_first = first == 1 || first == 3, colour_last = last == 1 || last == 3;
    if (grid_first != grid_last)
      column_major = grid_first;
    else if (colour_first != colour_last)
      column_major = colour_first;
    else
      return f.Error("data", "cannot tell its axis order (no 'data order' attribute and ambiguous shapes)");
  }
  UMBRA_ASSIGN_OR_RETURN(Array data, ReadArray(f, "data", column_major));
  const std::vector<hsize_t>& s = data.shape;  // logical: [Lx, Ly,] Sx, Sy, bounces, T, colours
  const size_t off = rank == 7 ? 2 : 0;
  const size_t sx = s[off], sy = s[off + 1], nb = s[off + 2], bins = s[off + 3], nc = s[off + 4];
  const size_t lx = rank == 7 ? s[0] : 1, ly = rank == 7 ? s[1] : 1;
  if (sx == 0 || sy == 0 || nb == 0 || bins == 0 || nc == 0 || lx == 0 || ly == 0)
    return f.Error("data", "has an empty dimension");

  Capture c;
  ScanGeometry& g = c.geometry;
  g.sensor_grid = {static_cast<int>(sx), static_cast<int>(sy)};
  UMBRA_ASSIGN_OR_RETURN(g.sensor_points, ReadGrid(f, "cameraGridPositions", column_major, sx, sy));
  UMBRA_ASSIGN_OR_RETURN(g.sensor_normals, NormalsOrWall(f, "cameraGridNormals", column_major, sx, sy));
  UMBRA_ASSIGN_OR_RETURN(g.sensor_origin, ReadVector3(f, "cameraPosition"));
  UMBRA_ASSIGN_OR_RETURN(g.laser_origin, ReadVector3(f, "laserPosition"));
  if (rank == 5) {
    g.layout = ScanLayout::kConfocalGrid;
    g.laser_grid = g.sensor_grid;
    g.laser_points = g.sensor_points;
    g.laser_normals = g.sensor_normals;
  } else {
    g.layout = (lx == 1 && ly == 1) ? ScanLayout::kSingleLaserGrid : ScanLayout::kLaserSensorGrids;
    g.laser_grid = {static_cast<int>(lx), static_cast<int>(ly)};
    UMBRA_ASSIGN_OR_RETURN(g.laser_points, ReadGrid(f, "laserGridPositions", column_major, lx, ly));
    UMBRA_ASSIGN_OR_RETURN(g.laser_normals, NormalsOrWall(f, "laserGridNormals", column_major, lx, ly));
  }

  UMBRA_ASSIGN_OR_RETURN(double delta_t, f.ReadScalar("deltaT"));
  if (!(delta_t > 0) || !std::isfinite(delta_t))
    return f.Error("deltaT", fmt::format("must be positive, got {}", delta_t));
  double t0 = 0;
  if (f.Has("t0")) {
    UMBRA_ASSIGN_OR_RETURN(t0, f.ReadScalar("t0"));
    if (!std::isfinite(t0)) return f.Error("t0", "is not finite");
  }
  c.time = TimeAxis::FromPath(static_cast<int>(bins), delta_t, t0, true);

  // Sum the bounce and colour axes, as tal does.
  const size_t measurements = lx * ly * sx * sy;
  c.histograms.assign(measurements * bins, 0.0f);
  std::vector<size_t> idx(rank);
  for (size_t l = 0; l < lx * ly; ++l)
    for (size_t m = 0; m < sx * sy; ++m)
      for (size_t t = 0; t < bins; ++t) {
        double sum = 0;
        for (size_t b = 0; b < nb; ++b)
          for (size_t col = 0; col < nc; ++col) {
            size_t k = 0;
            if (rank == 7) {
              idx[k++] = l / ly;
              idx[k++] = l % ly;
            }
            idx[k++] = m / sy;
            idx[k++] = m % sy;
            idx[k++] = b;
            idx[k++] = t;
            idx[k++] = col;
            sum += data.values[data.Offset(idx)];
          }
        if (!std::isfinite(sum)) return f.Error("data", "holds a value that is not finite");
        c.histograms[(l * sx * sy + m) * bins + t] = static_cast<float>(sum);
      }

  std::string scene = "original_format: HDF5_ZNLOS\n";
  for (const char* name : {"hiddenVolumePosition", "hiddenVolumeRotation", "hiddenVolumeSize"}) {
    if (!f.Has(name)) continue;
    auto v = f.Read<double>(name);
    if (!v.ok()) continue;
    scene += fmt::format("{}: [{}]\n", name, fmt::join(*v, ", "));
  }
  c.scene_info = scene;
  c.provenance = {{"source_file", f.path()},
                  {"source_format", "zaragoza_hdf5"},
                  {"data_order", column_major ? "column-major" : "row-major"},
                  {"bounces_summed", nb},
                  {"colours_summed", nc}};
  return c;
}

}  // namespace umbra::internal
