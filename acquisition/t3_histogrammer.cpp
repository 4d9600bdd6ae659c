#include "acquisition/t3_histogrammer.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/tttr/record_codec.h"

namespace umbra::acquisition {

using tttr::RecordLayout;

Status T3HistogramOptions::Validate() const {
  if (bins < 0 || bins > 65535)
    return InvalidArgumentError(fmt::format("histogram: bins {} out of range 0..65535", bins));
  if (!(bin_width_s >= 0) || !std::isfinite(bin_width_s)) {
    return InvalidArgumentError(fmt::format("histogram: bin_width_s must be >= 0, got {}", bin_width_s));
  }
  if (!std::isfinite(window_start_s)) return InvalidArgumentError("histogram: window_start_s must be finite");
  for (int c : channels) {
    if (c < 0 || c > 63)
      return InvalidArgumentError(fmt::format("histogram: channel {} out of range 0..63", c));
  }
  return points.Validate();
}

Result<T3Histogrammer> T3Histogrammer::Create(const tttr::RecordFormat& format, double sync_period_s,
                                              double resolution_s, T3HistogramOptions options) {
  UMBRA_RETURN_IF_ERROR(options.Validate());
  if (!format.is_t3()) return InvalidArgumentError(fmt::format("{} records are not T3 records", format.name));
  if (!(sync_period_s > 0) || !(resolution_s > 0)) {
    return InvalidArgumentError("histogram: sync period and resolution must be positive");
  }
  T3Histogrammer h;
  h.format_ = format;
  h.sync_period_s_ = sync_period_s;
  h.resolution_s_ = resolution_s;
  const std::uint32_t max_dtime = tttr::MaxDtime(format.layout);
  h.bin_width_s_ = options.bin_width_s > 0 ? options.bin_width_s : resolution_s;
  h.bins_ = options.bins > 0 ? options.bins : static_cast<int>(max_dtime + 1);
  if (h.bins_ > 65535) h.bins_ = 65535;
  h.slots_ = options.channels.empty() ? 1 : static_cast<int>(options.channels.size());
  h.stride_ = static_cast<size_t>(h.slots_) * static_cast<size_t>(h.bins_ + 1);
  // Histogram storage grows in blocks of about 1 MiB, or of max_points (a scan session's one point: a
  // fresh 1 MiB block per point would cost page faults that a scan of short dwells notices).
  h.points_per_block_ = std::max<std::int64_t>(1, static_cast<std::int64_t>((1u << 20) / (h.stride_ * 4)));
  if (options.points.max_points > 0)
    h.points_per_block_ = std::min(h.points_per_block_, options.points.max_points);

  h.bin_of_dtime_.resize(max_dtime + 1);
  for (std::uint32_t d = 0; d <= max_dtime; ++d) {
    // A small tolerance keeps exact multiples of the resolution from falling a bin short by rounding.
    // (Truncation is the floor here: x >= 0.)
    const double x = (d * resolution_s - options.window_start_s) / h.bin_width_s_ + 1e-9;
    h.bin_of_dtime_[d] =
        (x >= 0 && x < h.bins_) ? static_cast<std::uint16_t>(x) : static_cast<std::uint16_t>(h.bins_);
  }
  h.slot_of_channel_.fill(options.channels.empty() ? 0 : -1);
  for (size_t s = 0; s < options.channels.size(); ++s) {
    h.slot_of_channel_[static_cast<size_t>(options.channels[s])] = static_cast<int>(s);
  }
  h.other_channels_.assign(static_cast<size_t>(h.bins_ + 1), 0);
  h.overflow_row_.assign(static_cast<size_t>(h.bins_ + 1), 0);
  // Top-bit codes handled off the fast path: markers and codes the layout does not define.
  h.slow_top_.fill(1);
  if (format.layout == RecordLayout::kPicoHarpT3) {
    for (int c = 1; c <= tttr::kPicoHarpMaxChannel; ++c) h.slow_top_[static_cast<size_t>(c)] = 0;
    h.slow_top_[0xF] = 0;  // overflow, or a marker (dtime != 0): told apart in the loop
  } else {
    for (int c = 0; c < 64; ++c) h.slow_top_[static_cast<size_t>(c)] = 0;  // photons
    h.slow_top_[0x7F] = 0;                                                 // overflow
  }
  h.discard_.assign(h.stride_, 0);
  h.options_ = std::move(options);
  h.Rebase();
  switch (h.options_.points.delimiter) {
    case PointDelimiter::kNone:
    case PointDelimiter::kPhotonCount:
      h.NextPoint();
      break;
    case PointDelimiter::kSchedule:
      h.next_boundary_ = h.BoundaryNsync(0);
      break;
    case PointDelimiter::kMarker:
      break;
  }
  return h;
}

std::uint64_t T3Histogrammer::BoundaryNsync(std::int64_t point) const {
  const PointOptions& p = options_.points;
  return static_cast<std::uint64_t>(
      std::ceil((p.start_s + static_cast<double>(point) * p.dwell_s) / sync_period_s_ - 1e-9));
}

std::uint32_t* T3Histogrammer::PointData(std::int64_t point) const {
  const auto& block = blocks_[static_cast<size_t>(point / points_per_block_)];
  return const_cast<std::uint32_t*>(block.data()) + static_cast<size_t>(point % points_per_block_) * stride_;
}

void T3Histogrammer::Rebase() {
  std::uint32_t* base = open_ ? PointData(stored_ - 1) : discard_.data();
  const size_t row = static_cast<size_t>(bins_ + 1);
  const bool ph = format_.layout == RecordLayout::kPicoHarpT3;
  for (size_t top = 0; top < row_of_top_.size(); ++top) {
    row_of_top_[top] = slow_top_[top] ? nullptr : overflow_row_.data();
  }
  for (int c = 0; c < (ph ? 16 : 64); ++c) {
    if (ph && (c == 0 || c > tttr::kPicoHarpMaxChannel)) continue;
    const int slot = slot_of_channel_[static_cast<size_t>(c)];
    row_of_top_[static_cast<size_t>(c)] =
        slot < 0 ? other_channels_.data() : base + static_cast<size_t>(slot) * row;
  }
}

void T3Histogrammer::NextPoint() {
  if (done_) return;
  if (open_) {
    ++finished_;
    open_ = false;
  }
  const std::int64_t max = options_.points.max_points;
  if (max > 0 && finished_ >= max) {
    done_ = true;
    Rebase();
    return;
  }
  const std::uint64_t bytes = static_cast<std::uint64_t>(stored_ + 1) * stride_ * sizeof(std::uint32_t);
  if (bytes > options_.points.max_storage_bytes) {
    storage_error_ =
        FormatError(fmt::format("histogram storage would exceed {} bytes at point {} (a corrupt "
                                "stream, or too many points)",
                                options_.points.max_storage_bytes, finished_));
    done_ = true;
    Rebase();
    return;
  }
  if (stored_ % points_per_block_ == 0) {
    blocks_.emplace_back(static_cast<size_t>(points_per_block_) * stride_, 0u);
  }
  ++stored_;
  open_ = true;
  photons_left_ = options_.points.photons_per_point;
  Rebase();
}

void T3Histogrammer::OnMarker(std::uint16_t markers) {
  ++markers_;
  if (options_.points.delimiter == PointDelimiter::kMarker && (markers & options_.points.marker_mask) != 0) {
    NextPoint();
  }
}

void T3Histogrammer::AdvanceSchedule(std::uint64_t nsync) {
  while (!done_ && nsync >= next_boundary_) {
    NextPoint();
    next_boundary_ = BoundaryNsync(finished_ + 1);
  }
}

// The hot loop. The 7 (HydraHarp-style) or 4 (PicoHarp) top bits of a record select a histogram row:
// a photon channel's row, or the overflow row for overflow records, which also add their count to the
// wrap accumulator without a branch (overflow records are a large, random fraction of sparse streams and
// would otherwise cost a mispredicted branch each). Markers and invalid codes take the rare slow path.
template <RecordLayout L, PointDelimiter D>
Status T3Histogrammer::FeedImpl(std::span<const std::uint32_t> records) {
  constexpr bool kPicoHarp = L == RecordLayout::kPicoHarpT3;
  constexpr std::uint32_t kOverflowTop = kPicoHarp ? 0xFu : 0x7Fu;
  const std::uint16_t* bin_of = bin_of_dtime_.data();
  std::uint32_t* const* row_of = row_of_top_.data();
  constexpr std::uint32_t kDtimeMask = kPicoHarp ? 0xFFFu : 0x7FFFu;
  const bool counted = format_.counted_overflows;
  const std::uint64_t wrap = format_.wrap_period;
  std::uint64_t wraps = wraps_;
  for (size_t i = 0; i < records.size(); ++i) {
    const std::uint32_t r = records[i];
    std::uint32_t top, dtime, nsync;
    if constexpr (kPicoHarp) {
      top = r >> 28;
      dtime = (r >> 16) & 0xFFFu;
      nsync = r & 0xFFFFu;
    } else {
      top = r >> 25;
      dtime = (r >> 10) & 0x7FFFu;
      nsync = r & 0x3FFu;
    }
    std::uint32_t* row = row_of[top];  // null for markers and undefined codes
    bool slow = row == nullptr;
    if constexpr (kPicoHarp) slow |= (top == kOverflowTop) & (dtime != 0);  // a marker
    if (slow) [[unlikely]] {
      wraps_ = wraps;
      const tttr::RawRecord raw = tttr::DecodeRecord(L, r);
      if (raw.kind != tttr::RecordKind::kMarker) {
        consumed_ += i;
        failed_record_ = consumed_;
        return FormatError(
            fmt::format("record {}: 0x{:08x} is not a valid {} record", consumed_, r, format_.name));
      }
      OnMarker(raw.markers);
      continue;
    }
    const bool overflow = top == kOverflowTop;
    // Overflow count without a branch: nsync, or 1 where nsync is 0 or the format does not count.
    const std::uint32_t count = counted ? (nsync | static_cast<std::uint32_t>(nsync == 0)) : 1u;
    wraps += count & (0u - static_cast<std::uint32_t>(overflow));
    if constexpr (D == PointDelimiter::kSchedule) {
      const std::uint64_t t = wraps * wrap + nsync;
      if (!overflow && t >= next_boundary_) [[unlikely]] {
        wraps_ = wraps;
        AdvanceSchedule(t);
        row = row_of[top];  // the photon belongs to the point just opened
      }
    }
    // Overflow records land in the overflow row at a cell that varies with their count, so that runs of
    // them do not form one long read-modify-write chain on a single cell.
    ++row[bin_of[dtime | (nsync & kDtimeMask & (0u - static_cast<std::uint32_t>(overflow)))]];
    if constexpr (D == PointDelimiter::kPhotonCount) {
      if (!overflow && open_ && --photons_left_ == 0) [[unlikely]] {
        NextPoint();
      }
    }
  }
  wraps_ = wraps;
  consumed_ += records.size();
  return Status::Ok();
}

Status T3Histogrammer::Feed(std::span<const std::uint32_t> records) {
  Status s;
  const bool ph = format_.layout == RecordLayout::kPicoHarpT3;
  switch (options_.points.delimiter) {
    case PointDelimiter::kNone:
    case PointDelimiter::kMarker:
      s = ph ? FeedImpl<RecordLayout::kPicoHarpT3, PointDelimiter::kMarker>(records)
             : FeedImpl<RecordLayout::kHydraHarpT3, PointDelimiter::kMarker>(records);
      break;
    case PointDelimiter::kSchedule:
      s = ph ? FeedImpl<RecordLayout::kPicoHarpT3, PointDelimiter::kSchedule>(records)
             : FeedImpl<RecordLayout::kHydraHarpT3, PointDelimiter::kSchedule>(records);
      break;
    case PointDelimiter::kPhotonCount:
      s = ph ? FeedImpl<RecordLayout::kPicoHarpT3, PointDelimiter::kPhotonCount>(records)
             : FeedImpl<RecordLayout::kHydraHarpT3, PointDelimiter::kPhotonCount>(records);
      break;
  }
  UMBRA_RETURN_IF_ERROR(s);
  return storage_error_;
}

void T3Histogrammer::Finish() {
  if (open_) {
    ++finished_;
    open_ = false;
  }
  done_ = true;
  Rebase();
}

std::span<const std::uint32_t> T3Histogrammer::histogram(std::int64_t point, int slot) const {
  return {PointData(point) + static_cast<size_t>(slot) * (bins_ + 1), static_cast<size_t>(bins_)};
}

const HistogramSummary& T3Histogrammer::summary() const {
  HistogramSummary s;
  s.records = consumed_;
  s.markers = markers_;
  s.overflows = wraps_;
  const size_t row = static_cast<size_t>(bins_ + 1);
  for (std::int64_t p = 0; p < stored_; ++p) {
    const std::uint32_t* data = PointData(p);
    for (int slot = 0; slot < slots_; ++slot) {
      const std::uint32_t* h = data + slot * row;
      s.out_of_window += h[bins_];
      s.counted += std::accumulate(h, h + bins_, std::uint64_t{0});
    }
  }
  s.other_channels = std::accumulate(other_channels_.begin(), other_channels_.end(), std::uint64_t{0});
  s.unassigned = std::accumulate(discard_.begin(), discard_.end(), std::uint64_t{0});
  s.photons = s.counted + s.out_of_window + s.other_channels + s.unassigned;
  summary_ = s;
  return summary_;
}

}  // namespace umbra::acquisition
