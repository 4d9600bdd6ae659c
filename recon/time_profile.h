// Where a capture's light is in time, measured from the data: the direct (first-bounce) return of the wall
// with its instrument-response tail, the background floor and noise, and the third-bounce signal. Prepare
// uses it to gate the direct return and the methods to choose their depth window and defaults;
// `umbra info` prints it.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "core/capture.h"
#include "core/time_axis.h"

namespace umbra::recon {

struct TimeProfileOptions {
  // The direct return is searched up to this optical path beyond the largest laser-sensor distance on the
  // wall (its IRF main lobe and calibration offsets); an object this close to the wall is taken for it.
  double direct_search_m = 0.3;
  double box_m = 0.04;           // the aggregate histogram is summed in boxes of this much optical path
  double direct_sigmas = 20.0;   // a direct return stands this many noise sigmas above the floor
  double signal_sigmas = 8.0;    // signal boxes stand this many sigmas above the floor ...
  double signal_fraction = 0.1;  // ... and above this fraction of the brightest signal box
  Status Validate() const;
};

struct TimeProfile {
  int box_bins = 1;          // bins per box
  double floor_per_bin = 0;  // background of the aggregate (all measurements summed) per bin
  double noise_per_bin = 0;  // standard deviation of one measurement's bin (robust, from box differences)
  double min_pair_distance_m = 0, max_pair_distance_m = 0;  // |l - s| over the pairs (0 confocal)
  double depth_margin_m = 0;                                // added on both sides of DepthRange

  bool direct_found = false;
  int direct_peak_bin = -1;        // aggregate maximum of the direct return
  int gate_end_bin = 0;            // bins < this hold the direct return and its tail (per capture)
  std::vector<int> gate_end_bins;  // per measurement (its own peak's offset from the aggregate one)

  bool signal_found = false;
  int signal_first_bin = -1, signal_peak_bin = -1, signal_last_bin = -1;  // last: inclusive
  double signal_per_bin = 0;  // mean excess over the floor per measurement and bin in the signal range

  // Depth range [z0, z1] that third-bounce light of the signal range can come from for points over the
  // wall (a voxel at depth z returns no earlier than path 2z, sqrt(4z^2 + |l-s|^2) for a pair).
  bool DepthRange(const TimeAxis& time, double* z0, double* z1) const;
  nlohmann::json ToJson(const TimeAxis& time) const;  // bins and metres (path and depth = path / 2)
};

// `histograms` measurement-major on `time` (wall legs removed). `gate_end_bin` >= 0: the direct return is
// not searched, bins below it count as gated (a manual --gate).
TimeProfile AnalyzeTimeProfile(const ScanGeometry& geometry, const TimeAxis& time,
                               const std::vector<float>& histograms, const TimeProfileOptions& options,
                               int gate_end_bin = -1);

}  // namespace umbra::recon
