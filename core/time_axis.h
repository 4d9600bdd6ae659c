// TimeAxis: how histogram bins map to time of flight and optical path length (DESIGN.md section 2).
#pragma once

#include <cmath>

#include "core/status.h"
#include "core/units.h"

namespace umbra {

struct TimeAxis {
  int bins = 0;
  double bin_width_s = 0.0;  // width of one bin in seconds
  double start_s = 0.0;      // time of the left edge of bin 0 in seconds
  // True when the laser->wall and wall->sensor legs are part of the measured time (tal's
  // `t_accounts_first_and_last_bounces`; the Zaragoza dataset). False for rectified captures where t = 0 is
  // the moment light leaves the wall point (the O'Toole captures).
  bool includes_wall_legs = false;

  static TimeAxis FromPath(int bins, double bin_width_m, double path_start_m, bool includes_wall_legs) {
    return TimeAxis{bins, MetresToSeconds(bin_width_m), MetresToSeconds(path_start_m), includes_wall_legs};
  }

  double bin_width_m() const { return SecondsToMetres(bin_width_s); }
  double path_start_m() const { return SecondsToMetres(start_s); }
  double duration_s() const { return bins * bin_width_s; }
  double bin_centre_s(int i) const { return start_s + (i + 0.5) * bin_width_s; }
  double bin_centre_m(int i) const { return SecondsToMetres(bin_centre_s(i)); }

  // Index of the bin holding optical path length `path_m`, as a real number (bin i covers [i, i+1)).
  double FractionalBinOfPath(double path_m) const { return (path_m - path_start_m()) / bin_width_m(); }
  // Index of the bin holding `path_m`, or -1 when outside the axis.
  int BinOfPath(double path_m) const {
    const double f = std::floor(FractionalBinOfPath(path_m));
    return (f >= 0 && f < bins) ? static_cast<int>(f) : -1;
  }

  // Validate's limits: a histogram of at most 2^20 bins of at most 1 us (300 m of path), spanning at most
  // 1 ms (300 km of path) from a start within 1 ms: far beyond any transient, small enough that every
  // conversion to bins, metres and voxels stays finite and in range.
  static constexpr int kMaxBins = 1 << 20;
  static constexpr double kMaxBinWidthS = 1e-6;
  static constexpr double kMaxTimeS = 1e-3;

  Status Validate() const;
};

}  // namespace umbra
