// Reading the recordings each calibration kind needs, with an error that names the file and says what
// recording is needed when it is the wrong kind: a T2 photon stream (dead time, afterpulsing, dark counts),
// a measured IRF histogram (a jitter .mat with t_*/counts_*, a T3 PTU's microtime histogram, or a capture's
// direct return summed over its points), a capture (time zero, gain).
#pragma once

#include <string>
#include <vector>

#include "core/status.h"

namespace umbra::calibration {

struct DetectionTimes {
  std::vector<double> times_ps;  // absolute detection times of one channel, increasing
  int channel = 0;               // as PicoQuant's demos number it
  double resolution_ps = 0;
};

// The detections of `channel` (-1: the channel with the most photons) of a T2 PTU file.
Result<DetectionTimes> ReadT2DetectionTimes(const std::string& path, int channel);

// True for a PTU file holding T3 records.
bool IsT3Recording(const std::string& path);

// The microtime histogram of one channel (-1: the busiest) of a T3 PTU over the whole laser period (the
// sync period, T3's global resolution), and the laser pulses it spans (the last photon's sync count + 1).
struct PeriodHistogram {
  std::vector<double> counts;  // ceil(period / resolution) bins; microtimes beyond the period are dropped
  double bin_width_ps = 0, period_ps = 0, pulses = 0;
  int channel = 0;
};
Result<PeriodHistogram> ReadT3PeriodHistogram(const std::string& path, int channel);

// A histogram on a regular grid: bin k centred at times_ps[k].
struct MeasuredHistogram {
  std::vector<double> times_ps, counts;
  std::string what;  // where it came from, for reports
};

// The IRF histogram of a jitter .mat (t_1 in ps and counts_1, or the first t_* / counts_* pair), a T3 PTU
// (microtimes of the busiest channel), or any capture ReadCapture reads (all points summed), cut to the
// response: from 4 FWHM before its peak to 12 FWHM after (the data's own FWHM).
Result<MeasuredHistogram> ReadIrfHistogram(const std::string& path);

// Keeps the bins from `before` FWHM before the histogram's peak to `after` FWHM after it.
MeasuredHistogram CutAroundPeak(const MeasuredHistogram& h, double before, double after);

}  // namespace umbra::calibration
