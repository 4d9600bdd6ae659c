// Galvo geometry from direct-return times: the mirror command (volts) -> wall point mapping of one galvo
// path, fitted to the round-trip times of a calibration scan whose return comes back to the same galvo
// (laser and detector share it, as in the lab's calibration scans). The model is the drivers' ray model
// (drivers::RayWallPoint): optical angle = gain * volts + offset per axis, plus a skew (the Y axis' angle
// picking up skew * X volts), the ray from the mirror position hitting the wall z = 0; the direct return
// arrives at 2 |p - mirror| / c + time_zero.
//
// What times can and cannot tell: they give distances from the mirror, which do not change when the wall
// points are rotated about the wall normal through the mirror's foot or shifted along the wall together with
// the mirror. The mirror's x, y are therefore held at the given values and the galvo's axes aligned with the
// wall's x, y (or the given orientation); the fit estimates the mirror's distance to the wall, the gains,
// offsets and skew (and the time zero when asked; it is strongly correlated with the distance, so a timing
// calibration should fix it).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/status.h"

namespace umbra::calibration {

struct GalvoModel {
  Eigen::Vector3d mirror_position{0.0, 0.0, -1.0};  // wall frame, metres (z < 0)
  double gain_x_deg_per_v = 1.0, gain_y_deg_per_v = 1.0;
  double offset_x_deg = 0.0, offset_y_deg = 0.0;
  double skew_deg_per_v = 0.0;  // added to the Y angle per volt of X
  double time_zero_ps = 0.0;    // added to every round trip
  // The galvo frame in the wall frame (zero angles look along its third column), held: times cannot see
  // the rotation about the wall normal, and a tilt is nearly the same as the angle offsets.
  Eigen::Matrix3d orientation = Eigen::Matrix3d::Identity();

  Eigen::Vector3d WallPoint(double vx, double vy) const;
  double RoundTripPs(double vx, double vy) const;
};

struct GalvoFitOptions {
  GalvoModel initial;          // the starting point: nominal gains, the mirror's x, y (held), a guess of z
  bool fit_time_zero = false;  // otherwise `initial.time_zero_ps` is held
  bool fit_skew = true;
  Status Validate() const;
};

struct GalvoFitSummary {
  GalvoModel model;
  GalvoModel uncertainty;  // one standard deviation of each fitted parameter (0 held, infinite undetermined)
  std::vector<double> residuals_ps;  // measured - model per point
  double rms_residual_ps = 0.0;
  std::vector<Eigen::Vector3d> wall_points;  // the fitted mapping at each point's command
  std::string BriefReport() const;
};

// `volts[m]` = (X, Y) command of point m, `times_ps[m]` its measured direct-return time.
Result<GalvoFitSummary> FitGalvo(const std::vector<Eigen::Vector2d>& volts,
                                 const std::vector<double>& times_ps, const GalvoFitOptions& options);

}  // namespace umbra::calibration
