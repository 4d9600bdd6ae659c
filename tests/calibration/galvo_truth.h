// The galvo the calibration test and evaluation fit (tests/calibration/galvo_fit_test.cpp,
// bench/calibration/calibration_eval.cpp): a pair 12 mm apart (the data sheet's, held), 1.25 m from a wall
// tilted by 0.8 deg (the fit folds it into the X offset), gains near the data sheet's 4 deg/V.
#pragma once

#include <Eigen/Core>

#include "calibration/galvo_fit.h"

namespace umbra::testing {

inline calibration::GalvoModel GalvoTruth() {
  calibration::GalvoModel t;
  t.mirror_position = Eigen::Vector3d(0.03, -0.02, -1.25);
  t.mirror_separation_m = 0.012;
  t.tilt_deg = 0.8;
  t.gain_x_deg_per_v = -3.9, t.gain_y_deg_per_v = 4.1;
  t.offset_x_deg = 0.7, t.offset_y_deg = -0.4, t.skew_deg_per_v = 0.02;
  return t;
}

}  // namespace umbra::testing
