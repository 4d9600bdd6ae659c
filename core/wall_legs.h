// The wall legs in a measurement's time: the laser origin -> laser point and sensor point -> sensor origin
// paths (ScanGeometry::WallLegsLength) that a time axis with `includes_wall_legs` counts on top of the hidden
// scene's path, and that a rectified axis (t = 0 when light leaves the wall) does not. What a renderer adds
// to a path and a reconstruction removes from one.
#pragma once

#include "core/scan_geometry.h"
#include "core/time_axis.h"

namespace umbra {

// Metres: the wall legs of `measurement` where `time` includes them, else 0.
inline double WallLegsInTime(const ScanGeometry& geometry, const TimeAxis& time, int measurement) {
  return time.includes_wall_legs ? geometry.WallLegsLength(measurement) : 0.0;
}

}  // namespace umbra
