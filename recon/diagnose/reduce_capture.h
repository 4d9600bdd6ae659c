// A smaller capture for diagnosing large recordings: every k-th point of a grid with one measurement per
// point (confocal, or laser/sensor pairs like a galvo scan), bins summed in
// groups, and the bins before a first bin dropped (e.g. the direct wall return of a rectified capture,
// which the three-bounce model does not predict). Counts are summed, so they stay Poisson.
#pragma once

#include "core/capture.h"
#include "core/status.h"

namespace umbra::recon::diagnose {

struct ReduceOptions {
  int point_step = 1;       // keep grid points i * step + step / 2 in x and y
  int time_downsample = 1;  // sum this many bins
  int first_bin = 0;        // drop the bins before this one (input bins)
  bool identity() const { return point_step == 1 && time_downsample == 1 && first_bin == 0; }
  Status Validate() const;
};

// The acquisition order of the kept points is theirs in the input's order.
Result<Capture> ReduceCapture(const Capture& capture, const ReduceOptions& options);

}  // namespace umbra::recon::diagnose
