// A PTU file (+ an optional scan plan) histogrammed into a Capture's raw counts (`umbra convert
// file.ptu hist.h5 [--plan plan.json]`). T3 files: dtime histograms per scan point; T2 files: histograms
// of stop-channel times since the last start-channel event (channel 0, the sync) per scan point. Points
// come from the plan's `points_from` (marker / dwell / photons) in both.
#pragma once

#include <optional>
#include <string>

#include "acquisition/scan_plan.h"
#include "core/capture.h"
#include "core/status.h"

namespace umbra::acquisition {

struct PtuCaptureOptions {
  // Scan points and binning; without a plan the whole file is one measurement.
  std::optional<ScanPlan> plan;
  // Without a plan: bins and bin width (0: every dtime value at the native resolution for T3; 4096 bins of
  // the global resolution for T2), window start, channel (-1: all channels summed).
  int bins = 0;
  double bin_width_ps = 0.0;
  double window_start_ps = 0.0;
  int channel = -1;
  size_t chunk_records = 1 << 16;  // records read per chunk (bounded memory)
  Status Validate() const;
};

Result<Capture> HistogramPtu(const std::string& path, const PtuCaptureOptions& options);

// `umbra convert FILE.ptu`: the default options, with the scan plan read from `plan_path` when it is not "".
Result<Capture> PtuToCapture(const std::string& path, const std::string& plan_path);

}  // namespace umbra::acquisition
