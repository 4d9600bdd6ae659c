// GalvoScanner: a two-axis mirror that points the laser (and the SPAD) at relay-wall points.
// Angles are optical deflections in degrees (twice the mechanical tilt); the wall is z = 0 (DESIGN.md 2).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string>

#include "core/status.h"

namespace umbra::drivers {

struct MirrorAngles {
  double x_deg = 0.0;
  double y_deg = 0.0;
};

struct GalvoLimits {
  double x_min_deg = -20.0, x_max_deg = 20.0;
  double y_min_deg = -20.0, y_max_deg = 20.0;
  bool Contains(const MirrorAngles& a) const {
    return a.x_deg >= x_min_deg && a.x_deg <= x_max_deg && a.y_deg >= y_min_deg && a.y_deg <= y_max_deg;
  }
};

// Where the mirror sits in wall coordinates and how angles map to wall points: the beam leaves the mirror
// at `mirror_position` (z < 0, in front of the wall) along (tan x, tan y, 1); zero angles hit the point
// straight ahead. Two-axis galvos have a small mirror separation that this model leaves to calibration.
// The wall point (z = 0) of the ray leaving `mirror` along `orientation` (the galvo frame in the wall frame)
// times (tan x, tan y, 1), optical angles in radians; identity orientation: zero angles look along +z.
// Templated on the scalar so that calibration fits this same model (ceres::Jet).
template <typename T>
Eigen::Matrix<T, 3, 1> RayWallPoint(const Eigen::Matrix<T, 3, 1>& mirror, const T& x_rad, const T& y_rad,
                                    const Eigen::Matrix3d& orientation = Eigen::Matrix3d::Identity()) {
  using std::tan;
  const Eigen::Matrix<T, 3, 1> d =
      orientation.cast<T>() * Eigen::Matrix<T, 3, 1>(tan(x_rad), tan(y_rad), T(1));
  Eigen::Matrix<T, 3, 1> p = mirror - (mirror.z() / d.z()) * d;
  p.z() = T(0);
  return p;
}

struct GalvoGeometry {
  Eigen::Vector3d mirror_position{0.0, 0.0, -1.0};
  MirrorAngles WallToAngles(const Eigen::Vector3d& wall_point) const;
  Eigen::Vector3d AnglesToWall(const MirrorAngles& angles) const;
  Status Validate() const;
};

class GalvoScanner {
 public:
  virtual ~GalvoScanner() = default;

  // "Optotune MR-E-2 on /dev/ttyUSB0 (firmware 1.2.3)": names the device in every message.
  virtual std::string Describe() const = 0;
  virtual GalvoLimits limits() const = 0;
  // Starts a move; an out-of-limits target is an InvalidArgument naming the device and the limit.
  virtual Status MoveToAngles(const MirrorAngles& target) = 0;
  // Returns once the mirror has settled at the last target.
  virtual Status WaitSettled() = 0;
  // The position the controller reports now.
  virtual Result<MirrorAngles> ReadPosition() = 0;
  // Moves to the rest position (0, 0) and waits.
  virtual Status Park() = 0;
  // Pulses the marker output wired to the time tagger's marker input `channel` (1..4) so the record
  // stream shows where a scan point begins. Unimplemented where the controller has no trigger output.
  virtual Status EmitMarker(int channel) = 0;

  // Move to a wall point through `geometry()`, then settle.
  Status MoveToWallPoint(const Eigen::Vector3d& wall_point);
  const GalvoGeometry& geometry() const { return geometry_; }
  void set_geometry(const GalvoGeometry& geometry) { geometry_ = geometry; }

 protected:
  // The standard check, for implementations.
  Status CheckLimits(const MirrorAngles& target) const;

 private:
  GalvoGeometry geometry_;
};

}  // namespace umbra::drivers
