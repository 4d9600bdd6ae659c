#include "core/scan_geometry.h"

#include <fmt/format.h>
#include <cmath>

namespace umbra {

const char* ScanLayoutName(ScanLayout layout) {
  switch (layout) {
    case ScanLayout::kConfocalGrid:
      return "confocal_grid";
    case ScanLayout::kSingleLaserGrid:
      return "single_laser_grid";
    case ScanLayout::kLaserSensorGrids:
      return "laser_sensor_grids";
    case ScanLayout::kSensorList:
      return "sensor_list";
    case ScanLayout::kPairList:
      return "pair_list";
  }
  return "unknown";
}

int ScanGeometry::num_measurements() const {
  switch (layout) {
    case ScanLayout::kConfocalGrid:
    case ScanLayout::kSingleLaserGrid:
    case ScanLayout::kSensorList:
    case ScanLayout::kPairList:
      return static_cast<int>(sensor_points.size());
    case ScanLayout::kLaserSensorGrids:
      return static_cast<int>(laser_points.size() * sensor_points.size());
  }
  return 0;
}

MeasurementPair ScanGeometry::pair(int m) const {
  switch (layout) {
    case ScanLayout::kConfocalGrid:
    case ScanLayout::kPairList:
      return {m, m};
    case ScanLayout::kSingleLaserGrid:
    case ScanLayout::kSensorList:
      return {0, m};
    case ScanLayout::kLaserSensorGrids: {
      const int ns = static_cast<int>(sensor_points.size());
      return {m / ns, m % ns};
    }
  }
  return {0, 0};
}

double ScanGeometry::WallLegsLength(int measurement) const {
  const MeasurementPair p = pair(measurement);
  return (laser_points[p.laser] - laser_origin).norm() + (sensor_points[p.sensor] - sensor_origin).norm();
}

double GridCentre(int i, int n, double size_m) { return -0.5 * size_m + (i + 0.5) * size_m / n; }

std::vector<Eigen::Vector3d> PlanarGridPoints(GridSize grid, double wall_size_m) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(grid.count());
  for (int ix = 0; ix < grid.nx; ++ix)
    for (int iy = 0; iy < grid.ny; ++iy)
      points.emplace_back(GridCentre(ix, grid.nx, wall_size_m), GridCentre(iy, grid.ny, wall_size_m), 0.0);
  return points;
}

namespace {
std::vector<Eigen::Vector3d> WallNormals(size_t n) {
  return std::vector<Eigen::Vector3d>(n, Eigen::Vector3d::UnitZ());
}
}  // namespace

ScanGeometry ScanGeometry::ConfocalGrid(GridSize grid, double wall_size_m) {
  ScanGeometry g;
  g.layout = ScanLayout::kConfocalGrid;
  g.laser_grid = g.sensor_grid = grid;
  g.sensor_points = PlanarGridPoints(grid, wall_size_m);
  g.sensor_normals = WallNormals(g.sensor_points.size());
  g.laser_points = g.sensor_points;
  g.laser_normals = g.sensor_normals;
  return g;
}

ScanGeometry ScanGeometry::LaserSensorGrids(GridSize laser_grid, double laser_wall_size_m,
                                            GridSize sensor_grid, double sensor_wall_size_m) {
  ScanGeometry g;
  g.layout = ScanLayout::kLaserSensorGrids;
  g.laser_grid = laser_grid;
  g.sensor_grid = sensor_grid;
  g.laser_points = PlanarGridPoints(laser_grid, laser_wall_size_m);
  g.laser_normals = WallNormals(g.laser_points.size());
  g.sensor_points = PlanarGridPoints(sensor_grid, sensor_wall_size_m);
  g.sensor_normals = WallNormals(g.sensor_points.size());
  return g;
}

ScanGeometry ScanGeometry::SingleLaserGrid(const Eigen::Vector3d& laser_point, GridSize sensor_grid,
                                           double wall_size_m) {
  ScanGeometry g;
  g.layout = ScanLayout::kSingleLaserGrid;
  g.laser_grid = {1, 1};
  g.sensor_grid = sensor_grid;
  g.laser_points = {laser_point};
  g.laser_normals = WallNormals(1);
  g.sensor_points = PlanarGridPoints(sensor_grid, wall_size_m);
  g.sensor_normals = WallNormals(g.sensor_points.size());
  return g;
}

Status ScanGeometry::Validate() const {
  if (laser_points.size() != laser_normals.size())
    return InvalidArgumentError(fmt::format("scan geometry: {} laser points but {} laser normals",
                                            laser_points.size(), laser_normals.size()));
  if (sensor_points.size() != sensor_normals.size())
    return InvalidArgumentError(fmt::format("scan geometry: {} sensor points but {} sensor normals",
                                            sensor_points.size(), sensor_normals.size()));
  if (sensor_points.empty()) return InvalidArgumentError("scan geometry: no sensor points");
  if (laser_points.empty()) return InvalidArgumentError("scan geometry: no laser points");
  const size_t nl = laser_points.size(), ns = sensor_points.size();
  // A stored grid must describe the points it comes with (0 x 0: no grid), whatever the layout.
  auto check_grid = [](const GridSize& g, size_t points, const char* what) -> Status {
    const bool none = g.nx == 0 && g.ny == 0;
    if (!none && (g.nx <= 0 || g.ny <= 0 ||
                  static_cast<std::int64_t>(g.nx) * g.ny != static_cast<std::int64_t>(points)))
      return InvalidArgumentError(
          fmt::format("scan geometry: {} grid {}x{} does not hold its {} points", what, g.nx, g.ny, points));
    return Status::Ok();
  };
  UMBRA_RETURN_IF_ERROR(check_grid(laser_grid, nl, "laser"));
  UMBRA_RETURN_IF_ERROR(check_grid(sensor_grid, ns, "sensor"));
  constexpr double kMaxCoordinateM = 1000.0;
  auto check_points = [&](const std::vector<Eigen::Vector3d>& points, const char* what) -> Status {
    for (size_t i = 0; i < points.size(); ++i)
      if (!(points[i].cwiseAbs().maxCoeff() <= kMaxCoordinateM))
        return InvalidArgumentError(
            fmt::format("scan geometry: {} point {} ({}, {}, {}) is not finite within +-{} m", what, i,
                        points[i].x(), points[i].y(), points[i].z(), kMaxCoordinateM));
    return Status::Ok();
  };
  UMBRA_RETURN_IF_ERROR(check_points(laser_points, "laser"));
  UMBRA_RETURN_IF_ERROR(check_points(sensor_points, "sensor"));
  UMBRA_RETURN_IF_ERROR(check_points({laser_origin}, "laser origin"));
  UMBRA_RETURN_IF_ERROR(check_points({sensor_origin}, "sensor origin"));
  switch (layout) {
    case ScanLayout::kConfocalGrid:
      if (nl != ns)
        return InvalidArgumentError("scan geometry: confocal scan needs as many laser as sensor points");
      [[fallthrough]];
    case ScanLayout::kSingleLaserGrid:
      if (static_cast<size_t>(sensor_grid.count()) != ns)
        return InvalidArgumentError(fmt::format("scan geometry: sensor grid {}x{} does not hold {} points",
                                                sensor_grid.nx, sensor_grid.ny, ns));
      if (layout == ScanLayout::kSingleLaserGrid && nl != 1)
        return InvalidArgumentError("scan geometry: single-laser grid needs exactly one laser point");
      break;
    case ScanLayout::kLaserSensorGrids:
      if (static_cast<size_t>(laser_grid.count()) != nl || static_cast<size_t>(sensor_grid.count()) != ns)
        return InvalidArgumentError("scan geometry: grid sizes do not match the point counts");
      break;
    case ScanLayout::kSensorList:
      if (nl != 1) return InvalidArgumentError("scan geometry: sensor list needs exactly one laser point");
      break;
    case ScanLayout::kPairList:
      if (nl != ns)
        return InvalidArgumentError("scan geometry: pair list needs as many laser as sensor points");
      break;
  }
  auto check_normals = [](const std::vector<Eigen::Vector3d>& normals, const char* what) -> Status {
    for (size_t i = 0; i < normals.size(); ++i)
      if (!(std::abs(normals[i].norm() - 1.0) < 1e-3))
        return InvalidArgumentError(fmt::format("scan geometry: {} normal {} is not unit length", what, i));
    return Status::Ok();
  };
  UMBRA_RETURN_IF_ERROR(check_normals(laser_normals, "laser"));
  return check_normals(sensor_normals, "sensor");
}

}  // namespace umbra
