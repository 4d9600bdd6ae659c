// Small helpers shared by the sim tests.
#pragma once

#include <cmath>
#include <span>
#include <vector>

#include "core/capture.h"
#include "core/mesh.h"
#include "core/units.h"

namespace umbra::sim::testing {

// A square of side `size` centred at `centre`, facing the wall (normal -z) before `tilt_deg` about y.
Mesh Square(const Eigen::Vector3d& centre, double size, double tilt_deg = 0.0);

// Capture on a confocal grid with a time axis in path length.
Capture ConfocalCapture(int n, double wall_size_m, int bins, double bin_width_m, double path_start_m = 0.0);

double RelativeL2(std::span<const float> a, std::span<const float> b);
double Sum(std::span<const float> a);

}  // namespace umbra::sim::testing
