// Streaming T2 histogrammer: histograms of time differences between channels, for T2 (absolute timetag)
// streams. Channels are numbered as PicoQuant's demos print them (HydraHarp-style T2: 0 is the sync).
//  - kSinceStart: every stop event against the most recent start event (the T2 analogue of a T3 dtime
//    histogram when the start is the sync channel),
//  - kStartStop: only the first stop of each channel after each start (a classic start-stop TAC),
//  - kInterArrival: time between consecutive events of the same channel (dead time, afterpulsing).
// Bin b covers differences [window_start_s + b bin_width_s, window_start_s + (b+1) bin_width_s).
// Scan points (PointOptions) split the stream as for T3: a histogram set per point, a new point at each
// marker, per dwell time (true time from the T2 timetags) or per photon count of the histogrammed channels.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "acquisition/point_options.h"
#include "core/status.h"
#include "core/tttr/event_codec.h"
#include "core/tttr/record_format.h"

namespace umbra::acquisition {

enum class T2HistogramMode { kSinceStart, kStartStop, kInterArrival };

const char* T2HistogramModeName(T2HistogramMode mode);

struct T2HistogramOptions {
  T2HistogramMode mode = T2HistogramMode::kSinceStart;
  int start_channel = 0;
  // Channels that get a histogram; empty: every channel but the start (kInterArrival: every channel).
  std::vector<int> stop_channels;
  int bins = 1024;
  double bin_width_s = 0.0;  // 0: the global resolution
  double window_start_s = 0.0;
  PointOptions points;  // kNone: the whole stream is point 0
  Status Validate() const;
};

struct T2HistogramSummary {
  std::uint64_t records = 0;
  std::uint64_t events = 0;         // photons and syncs
  std::uint64_t counted = 0;        // differences that landed in a bin
  std::uint64_t out_of_window = 0;  // differences outside the bins
  std::uint64_t unassigned = 0;     // stops outside every point (before the first marker, after the last)
  std::uint64_t markers = 0;
  std::uint64_t overflows = 0;  // wrap periods
};

class T2Histogrammer {
 public:
  static constexpr int kMaxChannel = 64;

  static Result<T2Histogrammer> Create(const tttr::RecordFormat& format, double global_resolution_s,
                                       T2HistogramOptions options);
  // As T3Histogrammer::Feed.
  Status Feed(std::span<const std::uint32_t> records);

  int bins() const { return options_.bins; }
  double bin_width_s() const { return bin_width_s_; }
  // The histogram of `channel` at `point` (empty span for a channel without one or a point not opened).
  std::span<const std::uint32_t> histogram(std::int64_t point, int channel) const;
  std::span<const std::uint32_t> histogram(int channel) const { return histogram(0, channel); }
  // Points opened so far (kNone: 1; kMarker: one per delimiting marker).
  std::int64_t points() const { return points_; }
  // Points opened and closed again (by the next point's start, or at max_points).
  std::int64_t finished_points() const { return open_ ? points_ - 1 : points_; }
  const std::vector<int>& channels() const { return channels_; }
  const T2HistogramSummary& summary() const { return summary_; }
  std::uint64_t failed_record() const { return failed_record_; }

 private:
  T2Histogrammer(tttr::RecordFormat format) : decoder_(format) {}
  void OnEvent(int channel, std::uint64_t time);
  void Count(int channel, std::uint64_t diff);
  void NextPoint();
  std::uint64_t Boundary(std::int64_t point) const;  // kSchedule: first timetag of `point`

  tttr::EventDecoder decoder_;
  T2HistogramOptions options_;
  double global_resolution_s_ = 0, bin_width_s_ = 0, scale_ = 0, offset_ = 0;
  std::vector<int> channels_;
  std::vector<int> slot_;              // channel -> histogram index or -1
  std::vector<std::uint32_t> counts_;  // point x slot x bins
  std::int64_t points_ = 0;
  bool open_ = false;  // the last point takes events
  std::uint64_t next_boundary_ = 0;
  std::uint64_t photons_left_ = 0;
  Status point_status_;  // the storage limit, reported by Feed
  bool have_start_ = false;
  std::uint64_t last_start_ = 0;
  std::vector<std::uint8_t> armed_;       // kStartStop: channel waits for its first stop
  std::vector<std::uint64_t> last_time_;  // kInterArrival
  std::vector<std::uint8_t> seen_;
  T2HistogramSummary summary_;
  std::uint64_t failed_record_ = 0;
};

}  // namespace umbra::acquisition
