#include "drivers/galvo_scanner.h"

#include <fmt/format.h>

#include <cmath>

#include "core/units.h"

namespace umbra::drivers {

namespace {
constexpr double kDegPerRad = 180.0 / kPi;
}

MirrorAngles GalvoGeometry::WallToAngles(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - mirror_position;
  return {std::atan2(d.x(), d.z()) * kDegPerRad, std::atan2(d.y(), d.z()) * kDegPerRad};
}

Eigen::Vector3d GalvoGeometry::AnglesToWall(const MirrorAngles& a) const {
  return RayWallPoint<double>(mirror_position, a.x_deg / kDegPerRad, a.y_deg / kDegPerRad);
}

Status GalvoGeometry::Validate() const {
  if (!(mirror_position.z() < 0.0))
    return InvalidArgumentError(fmt::format(
        "galvo geometry: mirror z = {} m must be in front of the wall (z < 0)", mirror_position.z()));
  return Status::Ok();
}

Status GalvoScanner::CheckLimits(const MirrorAngles& t) const {
  const GalvoLimits l = limits();
  if (l.Contains(t)) return Status::Ok();
  return InvalidArgumentError(
      fmt::format("{}: target ({:.4f}, {:.4f}) deg is outside the limits x [{}, {}], y [{}, {}] deg",
                  Describe(), t.x_deg, t.y_deg, l.x_min_deg, l.x_max_deg, l.y_min_deg, l.y_max_deg));
}

Status GalvoScanner::MoveToWallPoint(const Eigen::Vector3d& wall_point) {
  UMBRA_RETURN_IF_ERROR(MoveToAngles(geometry_.WallToAngles(wall_point)));
  return WaitSettled();
}

}  // namespace umbra::drivers
