// Streaming T3 histogrammer: dtime histograms per channel and per scan point, fed record chunks of any
// size as they arrive (file or device), queried for finished points while the stream goes on.
// Bin b covers dtime times [window_start_s + b bin_width_s, window_start_s + (b+1) bin_width_s); a dtime
// value d falls at time d x resolution. When bin_width_s is not a whole multiple of the resolution,
// bins hold unequal numbers of dtime values (the usual TCSPC re-binning artefact).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "acquisition/point_options.h"
#include "core/status.h"
#include "core/tttr/record_format.h"

namespace umbra::acquisition {

struct T3HistogramOptions {
  int bins = 0;              // 0: every dtime value at the native resolution
  double bin_width_s = 0.0;  // 0: the file's dtime resolution
  double window_start_s = 0.0;
  // Channels (numbered as PicoQuant's demos) to histogram separately; empty: all channels summed into
  // one histogram.
  std::vector<int> channels;
  PointOptions points;
  Status Validate() const;
};

// What happened to the records fed so far.
struct HistogramSummary {
  std::uint64_t records = 0;
  std::uint64_t photons = 0;         // records on input channels
  std::uint64_t counted = 0;         // photons that landed in a histogram bin
  std::uint64_t out_of_window = 0;   // photons of a histogrammed channel outside the bins
  std::uint64_t other_channels = 0;  // photons on channels not histogrammed
  std::uint64_t unassigned = 0;      // photons outside every point (before the first, after the last)
  std::uint64_t markers = 0;
  std::uint64_t overflows = 0;  // wrap periods
};

class T3Histogrammer {
 public:
  // `sync_period_s`: MeasDesc_GlobalResolution; `resolution_s`: MeasDesc_Resolution.
  static Result<T3Histogrammer> Create(const tttr::RecordFormat& format, double sync_period_s,
                                       double resolution_s, T3HistogramOptions options);

  T3Histogrammer(T3Histogrammer&&) = default;
  T3Histogrammer& operator=(T3Histogrammer&&) = default;
  T3Histogrammer(const T3Histogrammer&) = delete;  // holds pointers into its own buffers
  T3Histogrammer& operator=(const T3Histogrammer&) = delete;

  // Histograms the next records of the stream. An invalid record stops it: the error names its index in
  // the stream (see failed_record()); the records before it are counted.
  Status Feed(std::span<const std::uint32_t> records);
  // End of stream: the open point (if any) is finished.
  void Finish();

  int bins() const { return bins_; }
  double bin_width_s() const { return bin_width_s_; }
  // Histograms per point: one per listed channel, or one (the sum) when no channels were listed.
  int num_slots() const { return slots_; }
  const std::vector<int>& channels() const { return options_.channels; }
  // Points whose histograms are complete; point p's histograms stay valid until the object goes.
  std::int64_t finished_points() const { return finished_; }
  // Points with storage (finished, plus the open one).
  std::int64_t stored_points() const { return stored_; }
  std::span<const std::uint32_t> histogram(std::int64_t point, int slot) const;
  const HistogramSummary& summary() const;
  std::uint64_t records_consumed() const { return consumed_; }
  // Wrap periods so far (overflow records counted by their count field).
  std::uint64_t overflows() const { return wraps_; }
  std::uint64_t failed_record() const { return failed_record_; }

 private:
  T3Histogrammer() = default;
  template <tttr::RecordLayout L, PointDelimiter D>
  Status FeedImpl(std::span<const std::uint32_t> records);
  void OnMarker(std::uint16_t markers);
  void AdvanceSchedule(std::uint64_t nsync);
  void NextPoint();
  void Rebase();
  std::uint32_t* PointData(std::int64_t point) const;
  std::uint64_t BoundaryNsync(std::int64_t point) const;

  tttr::RecordFormat format_;
  T3HistogramOptions options_;
  double sync_period_s_ = 0, resolution_s_ = 0, bin_width_s_ = 0;
  int bins_ = 0, slots_ = 0;
  size_t stride_ = 0;  // uint32 per point: slots x (bins + 1); the last column takes out-of-window photons
  std::vector<std::uint16_t> bin_of_dtime_;  // dtime -> bin, `bins_` when outside the window
  std::array<int, 64> slot_of_channel_{};    // channel field -> slot, or -1 (not histogrammed)
  // Where a record goes by its top bits (HydraHarp-style: special + channel, 7 bits; PicoHarp: channel,
  // 4 bits): a photon channel's slot row in the open point, the other-channel row, the discard rows when
  // no point is open, or the overflow row. Updated when a point opens or closes.
  std::array<std::uint32_t*, 128> row_of_top_{};
  std::array<std::uint8_t, 128> slow_top_{};  // 1: markers and undefined codes
  std::vector<std::uint32_t> overflow_row_;   // where overflow records' (unused) increments go
  // Point storage in blocks, so that growing never copies finished points.
  std::vector<std::vector<std::uint32_t>> blocks_;
  std::int64_t points_per_block_ = 1;
  std::int64_t stored_ = 0;
  std::vector<std::uint32_t> other_channels_;  // one row: photons on channels not histogrammed
  std::vector<std::uint32_t> discard_;         // slots rows: photons outside any point
  bool open_ = false, done_ = false;
  std::int64_t finished_ = 0;
  std::uint64_t wraps_ = 0;  // overflow accumulator (wrap periods)
  std::uint64_t next_boundary_ = 0;
  std::uint64_t photons_left_ = 0;
  std::uint64_t consumed_ = 0, failed_record_ = 0;
  std::uint64_t photons_ = 0, markers_ = 0;
  mutable HistogramSummary summary_;
  Status storage_error_;
};

}  // namespace umbra::acquisition
