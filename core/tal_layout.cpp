#include "core/tal_layout.h"

#include <fmt/format.h>

#include <cmath>

namespace umbra {

namespace {

// numpy.allclose with its default tolerances, tal's confocal test.
bool AllClose(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (std::abs(a[i][k] - b[i][k]) > 1e-8 + 1e-5 * std::abs(b[i][k])) return false;
  return true;
}

GridSize Grid2(const std::vector<size_t>& dims, size_t first) {
  return GridSize{static_cast<int>(dims[first]), static_cast<int>(dims[first + 1])};
}

size_t Product(const std::vector<size_t>& dims) {
  size_t n = 1;
  for (size_t d : dims) n *= d;
  return n;
}

}  // namespace

int TalHRank(TalHFormat format) {
  switch (format) {
    case TalHFormat::kTSxSy:
      return 3;
    case TalHFormat::kTLxLySxSy:
      return 5;
    case TalHFormat::kTSi:
      return 2;
    case TalHFormat::kTLiSi:
      return 3;
    case TalHFormat::kUnknown:
      break;
  }
  return -1;
}

TalHFormat TalHFormatOfRank(size_t rank) {
  return rank == 3   ? TalHFormat::kTSxSy
         : rank == 5 ? TalHFormat::kTLxLySxSy
         : rank == 2 ? TalHFormat::kTSi
                     : TalHFormat::kUnknown;
}

TalShape TalShapeOf(const ScanGeometry& g) {
  auto dims = [](GridSize s) { return std::vector<size_t>{size_t(s.nx), size_t(s.ny)}; };
  const size_t ns = g.sensor_points.size(), nl = g.laser_points.size();
  TalShape s;
  switch (g.layout) {
    case ScanLayout::kConfocalGrid:
      s.sensor_shape = s.laser_shape = dims(g.sensor_grid);
      break;
    case ScanLayout::kSingleLaserGrid:
      s.sensor_shape = dims(g.sensor_grid);
      s.laser_shape = {1, 1};
      break;
    case ScanLayout::kLaserSensorGrids:
      s.h_format = TalHFormat::kTLxLySxSy;
      s.laser_shape = dims(g.laser_grid);
      s.sensor_shape = dims(g.sensor_grid);
      s.h_dims = s.laser_shape;
      break;
    case ScanLayout::kSensorList:
      s.h_format = TalHFormat::kTSi;
      s.sensor_shape = {ns};
      s.laser_shape = {1};
      break;
    case ScanLayout::kPairList:
      // A pair list that fills a grid (e.g. two galvos scanning in step) keeps its grid shape.
      if (static_cast<size_t>(g.sensor_grid.count()) == ns && g.laser_grid == g.sensor_grid && ns > 0) {
        s.sensor_shape = s.laser_shape = dims(g.sensor_grid);
      } else {
        s.h_format = TalHFormat::kTSi;
        s.sensor_shape = {ns};
        s.laser_shape = {nl};
      }
      break;
  }
  s.h_dims.insert(s.h_dims.end(), s.sensor_shape.begin(), s.sensor_shape.end());
  return s;
}

Result<ScanGeometry> GeometryFromTal(TalHFormat h_format, const std::vector<size_t>& h_dims,
                                     std::vector<Eigen::Vector3d> sensor_points,
                                     std::vector<Eigen::Vector3d> laser_points,
                                     std::optional<ScanLayout> stored, const TalArrayError& error) {
  if (TalHRank(h_format) < 0 || h_dims.size() + 1 != static_cast<size_t>(TalHRank(h_format)))
    return error("H",
                 fmt::format("expected rank 2 (T, Si), 3 (T, Sx, Sy) or 5 (T, Lx, Ly, Sx, Sy), got rank {}",
                             h_dims.size() + 1));
  ScanGeometry g;
  g.sensor_points = std::move(sensor_points);
  g.laser_points = std::move(laser_points);
  const size_t ns = g.sensor_points.size(), nl = g.laser_points.size();
  auto need = [&](const char* array, size_t have, size_t want, const char* what) -> Status {
    if (have != want)
      return error(array, fmt::format("holds {} points but H has {} {} positions", have, want, what));
    return Status::Ok();
  };
  // One laser point: a single laser; tal's confocal test; as many laser as sensor points: pairs.
  auto paired_layout = [&](ScanLayout single) -> Result<ScanLayout> {
    if (stored) return *stored;
    if (nl == 1) return single;
    if (AllClose(g.laser_points, g.sensor_points)) return ScanLayout::kConfocalGrid;
    if (nl == ns) return ScanLayout::kPairList;
    return error("laser_grid_xyz", fmt::format("{} laser points do not pair with {} sensor points", nl, ns));
  };
  switch (h_format) {
    case TalHFormat::kTSxSy: {
      g.sensor_grid = Grid2(h_dims, 0);
      UMBRA_RETURN_IF_ERROR(need("sensor_grid_xyz", ns, Product(h_dims), "sensor"));
      UMBRA_ASSIGN_OR_RETURN(g.layout, paired_layout(ScanLayout::kSingleLaserGrid));
      if (g.layout == ScanLayout::kSingleLaserGrid)
        g.laser_grid = {1, 1};
      else if (g.layout == ScanLayout::kConfocalGrid || g.layout == ScanLayout::kPairList)
        g.laser_grid = g.sensor_grid;
      else
        return error("H_format",
                     fmt::format("layout '{}' does not fit H_format T_Sx_Sy", ScanLayoutName(g.layout)));
      break;
    }
    case TalHFormat::kTSi: {
      UMBRA_RETURN_IF_ERROR(need("sensor_grid_xyz", ns, h_dims[0], "sensor"));
      if (stored) {
        g.layout = *stored;
      } else if (nl == 1) {
        g.layout = ScanLayout::kSensorList;
      } else if (nl == ns) {
        g.layout = ScanLayout::kPairList;  // tal's "laser paired to sensor", confocal or not
      } else {
        return error("laser_grid_xyz",
                     fmt::format("{} laser points do not pair with {} sensor points", nl, ns));
      }
      g.sensor_grid = {static_cast<int>(ns), 1};
      g.laser_grid = g.layout == ScanLayout::kSensorList     ? GridSize{1, 1}
                     : g.layout == ScanLayout::kConfocalGrid ? g.sensor_grid
                                                             : GridSize{0, 0};
      break;
    }
    case TalHFormat::kTLxLySxSy:
    case TalHFormat::kTLiSi: {
      // Every laser point with every sensor point: grids (T, Lx, Ly, Sx, Sy) or lists (T, Li, Si).
      g.layout = ScanLayout::kLaserSensorGrids;
      const bool grids = h_format == TalHFormat::kTLxLySxSy;
      g.laser_grid = grids ? Grid2(h_dims, 0) : GridSize{static_cast<int>(h_dims[0]), 1};
      g.sensor_grid = grids ? Grid2(h_dims, 2) : GridSize{static_cast<int>(h_dims[1]), 1};
      UMBRA_RETURN_IF_ERROR(need("sensor_grid_xyz", ns, g.sensor_grid.count(), "sensor"));
      UMBRA_RETURN_IF_ERROR(need("laser_grid_xyz", nl, g.laser_grid.count(), "laser"));
      break;
    }
    case TalHFormat::kUnknown:
      break;
  }
  g.sensor_normals.assign(ns, Eigen::Vector3d::UnitZ());
  g.laser_normals.assign(nl, Eigen::Vector3d::UnitZ());
  return g;
}

}  // namespace umbra
