// The detector the calibration tests simulate and then estimate: 40 ns dead time, 3 % afterpulsing with a
// 50 ns time constant, 2 kHz dark counts.
#pragma once

#include "core/sensor_model.h"

namespace umbra::testing {

inline SensorModel CalibrationDetector() {
  SensorModel m = SensorModel::Ideal();
  m.dead_time_ns = 40.0;
  m.afterpulsing_probability = 0.03;
  m.afterpulsing_tau_ns = 50.0;
  m.dark_count_rate_hz = 2000.0;
  return m;
}

}  // namespace umbra::testing
