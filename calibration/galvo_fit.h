// Galvo geometry from direct-return times: the mirror command (volts) -> wall point mapping of one galvo
// path, fitted to the round-trip times of a calibration scan whose return comes back to the same galvo
// (laser and detector share it, as in the lab's calibration scans). The model is the drivers' ray model
// (drivers::TraceGalvoRay, the two-mirror galvo the simulated scanner points with): optical angle = gain *
// volts + offset per axis, plus a skew (the Y axis' angle picking up skew * X volts), the X and Y mirrors
// `mirror_separation_m` apart, the galvo tilted against the wall about its y axis; the direct return
// arrives at 2 * (the beam's path from the X mirror) / c + time_zero.
//
// What times can and cannot tell: they give path lengths from the galvo, which do not change when the wall
// points are rotated about the wall normal through the mirror's foot or shifted along the wall together with
// the mirror. The mirror's x, y and the rotation about the wall normal are therefore held at the given
// values; the fit estimates the mirror's distance to the wall (the wall's offset), the wall's tilt, the
// mirror separation, the gains, offsets and skew. Of the tilt, the part about the galvo's x axis (the Y
// mirror's axis) is exactly a Y angle offset (the ray (tan x, sin y, cos y) turns about x), so only the
// rotation about the galvo's y axis is a parameter of its own (and the time zero when asked; it is
// strongly correlated with the distance, so a timing calibration should fix it).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/status.h"
#include "drivers/galvo_scanner.h"

namespace umbra::calibration {

struct GalvoModel {
  Eigen::Vector3d mirror_position{0.0, 0.0, -1.0};  // wall frame, metres (z < 0)
  double gain_x_deg_per_v = 1.0, gain_y_deg_per_v = 1.0;
  double offset_x_deg = 0.0, offset_y_deg = 0.0;
  double skew_deg_per_v = 0.0;       // added to the Y angle per volt of X
  double time_zero_ps = 0.0;         // added to every round trip
  double mirror_separation_m = 0.0;  // X mirror to Y mirror
  // The galvo frame in the wall frame (zero angles look along its third column) before the tilt: times
  // cannot see the rotation about the wall normal.
  Eigen::Matrix3d orientation = Eigen::Matrix3d::Identity();
  double tilt_deg = 0.0;  // the wall's tilt: the galvo frame turned about its y axis (orientation R_y)

  // The drivers' geometry of this model (tilt applied), what a scanner is given.
  drivers::GalvoGeometry Geometry() const;
  drivers::MirrorAngles Angles(double vx, double vy) const;  // optical angles of a command
  Eigen::Vector3d WallPoint(double vx, double vy) const;
  double RoundTripPs(double vx, double vy) const;
};

struct GalvoFitOptions {
  GalvoModel initial;          // the starting point: nominal gains, the mirror's x, y (held), a guess of z
  bool fit_time_zero = false;  // otherwise `initial.time_zero_ps` is held
  // The held time zero's one standard deviation (from the timing calibration that gave it): a time zero
  // off by dt moves the fit as times off by -dt would, and that is added to the others' uncertainty.
  double time_zero_sigma_ps = 0.0;
  bool fit_skew = true;
  bool fit_separation = true;
  bool fit_tilt = true;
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
