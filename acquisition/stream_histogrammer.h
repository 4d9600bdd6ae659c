// Per-point histograms of a T2 or a T3 record stream, the same quantity in both modes: T3 the dtime
// histogram (T3Histogrammer), T2 each photon's time since the latest sync record (T2Histogrammer,
// kSinceStart from channel 0). Used by the scan session (live, one point at a time) and by `umbra convert`
// of PTU files (a whole recorded scan).
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "acquisition/point_options.h"
#include "acquisition/t2_histogrammer.h"
#include "acquisition/t3_histogrammer.h"
#include "core/status.h"
#include "core/tttr/record_format.h"

namespace umbra::acquisition {

struct StreamHistogramOptions {
  int bins = 0;              // T3: 0 = one bin per dtime value; T2: must be positive
  double bin_width_s = 0.0;  // 0: the native resolution
  double window_start_s = 0.0;
  int channel = -1;  // -1: every photon channel, summed
  PointOptions points;
};

class StreamHistogrammer {
 public:
  // `global_resolution_s`: T3 the sync period, T2 the timetag unit; `resolution_s`: T3 the dtime unit.
  static Result<StreamHistogrammer> Create(const tttr::RecordFormat& format, double global_resolution_s,
                                           double resolution_s, const StreamHistogramOptions& options);

  Status Feed(std::span<const std::uint32_t> records);
  // The stream has ended: T3 closes the open point (T2 needs nothing).
  void Finish();

  int bins() const { return t3_ ? t3_->bins() : t2_->bins(); }
  double bin_width_s() const { return t3_ ? t3_->bin_width_s() : t2_->bin_width_s(); }
  // Points closed so far (by the next point's start, the dwell or photon count, or max_points).
  std::int64_t finished_points() const { return t3_ ? t3_->finished_points() : t2_->finished_points(); }
  // Points holding data at the end of a stream: T3 those closed by Finish(), T2 every point opened.
  std::int64_t recorded_points() const { return t3_ ? t3_->finished_points() : t2_->points(); }
  // Adds the histogram of `point` (the channel of the options, or all summed) to `out` (bins() values).
  void AddCounts(std::int64_t point, std::span<std::uint32_t> out) const;
  std::uint64_t counted() const { return t3_ ? t3_->summary().counted : t2_->summary().counted; }
  std::uint64_t failed_record() const { return t3_ ? t3_->failed_record() : t2_->failed_record(); }

  // The mode's own histogrammer, for its summary (exactly one is set).
  const T3Histogrammer* t3() const { return t3_ ? &*t3_ : nullptr; }
  const T2Histogrammer* t2() const { return t2_ ? &*t2_ : nullptr; }

 private:
  StreamHistogrammer() = default;
  std::optional<T3Histogrammer> t3_;
  std::optional<T2Histogrammer> t2_;
};

}  // namespace umbra::acquisition
