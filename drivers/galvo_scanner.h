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

// The ray model of a two-mirror galvo (Marshall & Stutz, Handbook of Optical and Laser Scanning, ch. 11):
// the beam turns first at the X mirror, travels the mirror separation e to the Y mirror, whose rotation axis
// is parallel to the galvo frame's x and passes through `y_mirror`, and leaves it towards the wall. In the
// galvo frame (the X mirror at (0, 0, -e), optical angles x, y in radians) the beam meets the Y mirror at
// (e tan x, 0, 0) and leaves along (tan x / cos y, tan y, 1), so a plane at distance D is hit at
// ((D / cos y + e) tan x, D tan y): the pincushion of real galvo pairs; e = 0 is one common pivot.
// `orientation` is the galvo frame in the wall frame (zero angles look along its third column); the wall is
// z = 0. `path_m` is the beam's length from the X mirror to the wall (e / cos x + the leg from the Y
// mirror), what a direct return's round trip measures. Templated on the scalar so that calibration fits
// this same model (ceres::Jet).
template <typename T>
struct GalvoRay {
  Eigen::Matrix<T, 3, 1> wall_point;
  T path_m;
};

template <typename T>
GalvoRay<T> TraceGalvoRay(const Eigen::Matrix<T, 3, 1>& y_mirror, const T& x_rad, const T& y_rad,
                          const T& separation_m, const Eigen::Matrix<T, 3, 3>& orientation) {
  using std::cos;
  using std::tan;
  const T tx = tan(x_rad);
  const Eigen::Matrix<T, 3, 1> origin = y_mirror + orientation.col(0) * (separation_m * tx);
  const Eigen::Matrix<T, 3, 1> d = orientation * Eigen::Matrix<T, 3, 1>(tx / cos(y_rad), tan(y_rad), T(1));
  GalvoRay<T> ray;
  ray.wall_point = origin - (origin.z() / d.z()) * d;
  ray.wall_point.z() = T(0);
  ray.path_m = separation_m / cos(x_rad) + (ray.wall_point - origin).norm();
  return ray;
}

// Where the galvo sits in wall coordinates and how optical angles map to wall points (TraceGalvoRay).
struct GalvoGeometry {
  Eigen::Vector3d mirror_position{0.0, 0.0, -1.0};  // the Y mirror's axis point, where the beam leaves
  double mirror_separation_m = 0.0;                 // X mirror to Y mirror along the beam
  Eigen::Matrix3d orientation = Eigen::Matrix3d::Identity();  // galvo frame in the wall frame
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
