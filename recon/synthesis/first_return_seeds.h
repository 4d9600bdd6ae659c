// Seeds for the blob field taken from the capture itself, for captures where no baseline finds a surface
// (very coarse scans, very coarse time bins): for every measurement with significant signal, the first bin
// that rises above a quarter of its peak (over the background) gives the length r of the shortest hidden
// path laser point -> x -> sensor point; the seed is the point of that ellipsoid straight out from the
// midpoint m of the two wall points along the wall normal +z, x = m + d z with d = sqrt((r/2)^2 - h^2),
// h half the laser-sensor distance (d = r/2 when confocal). It is the closest surface point when the
// object lies in front of the wall point and a point on the sphere of first returns otherwise: a coarse
// ellipsoid backprojection at the first return, which the fit then corrects (the residual decides).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/capture.h"

namespace umbra::recon::synthesis {

struct FirstReturnSeed {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // on the wall-facing side of the hidden scene
  double signal = 0;                                // counts above the background in the measurement
};

// Measurements whose peak exceeds the background (the median bin of the capture) by less than five
// standard deviations of Poisson noise give no seed.
std::vector<FirstReturnSeed> FirstReturnSeeds(const Capture& capture);

}  // namespace umbra::recon::synthesis
