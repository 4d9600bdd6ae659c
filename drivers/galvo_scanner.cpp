#include "drivers/galvo_scanner.h"

#include <fmt/format.h>

#include <Eigen/LU>
#include <cmath>

#include "core/units.h"

namespace umbra::drivers {

namespace {
constexpr double kDegPerRad = 180.0 / kPi;
}

// The inverse of TraceGalvoRay in closed form: in the galvo frame q = p - y_mirror = (e tan x, 0, 0) + s
// (tan x / cos y, tan y, 1), so tan y = q_y / q_z and tan x = q_x / (e + q_z / cos y).
MirrorAngles GalvoGeometry::WallToAngles(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = orientation.transpose() * (p - mirror_position);
  const double y = std::atan2(q.y(), q.z());
  const double x = std::atan2(q.x(), mirror_separation_m + q.z() / std::cos(y));
  return {x * kDegPerRad, y * kDegPerRad};
}

Eigen::Vector3d GalvoGeometry::AnglesToWall(const MirrorAngles& a) const {
  return TraceGalvoRay<double>(mirror_position, a.x_deg / kDegPerRad, a.y_deg / kDegPerRad,
                               mirror_separation_m, orientation)
      .wall_point;
}

Status GalvoGeometry::Validate() const {
  if (!(orientation.transpose() * orientation).isApprox(Eigen::Matrix3d::Identity(), 1e-9) ||
      orientation.determinant() < 0)
    return InvalidArgumentError("galvo geometry: the orientation must be a rotation");
  if (!(mirror_position.z() * orientation(2, 2) < 0.0))
    return InvalidArgumentError(fmt::format(
        "galvo geometry: the mirror (z = {} m) must face the wall z = 0 from the side it looks at",
        mirror_position.z()));
  if (!(mirror_separation_m >= 0.0))
    return InvalidArgumentError(
        fmt::format("galvo geometry: mirror separation {} m must not be negative", mirror_separation_m));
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
