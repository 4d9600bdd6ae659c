#include "acquisition/t2_histogrammer.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>

namespace umbra::acquisition {

const char* T2HistogramModeName(T2HistogramMode mode) {
  switch (mode) {
    case T2HistogramMode::kSinceStart:
      return "since_start";
    case T2HistogramMode::kStartStop:
      return "start_stop";
    case T2HistogramMode::kInterArrival:
      return "inter_arrival";
  }
  return "since_start";
}

Status T2HistogramOptions::Validate() const {
  if (bins <= 0 || bins > (1 << 24))
    return InvalidArgumentError(fmt::format("T2 histogram: bins {} out of range", bins));
  if (!(bin_width_s >= 0) || !std::isfinite(bin_width_s)) {
    return InvalidArgumentError(fmt::format("T2 histogram: bin_width_s must be >= 0, got {}", bin_width_s));
  }
  if (!std::isfinite(window_start_s))
    return InvalidArgumentError("T2 histogram: window_start_s must be finite");
  auto bad = [](int c) { return c < 0 || c > T2Histogrammer::kMaxChannel; };
  if (bad(start_channel))
    return InvalidArgumentError(fmt::format("T2 histogram: start channel {} out of range", start_channel));
  for (int c : stop_channels) {
    if (bad(c)) return InvalidArgumentError(fmt::format("T2 histogram: channel {} out of range 0..64", c));
  }
  return points.Validate();
}

Result<T2Histogrammer> T2Histogrammer::Create(const tttr::RecordFormat& format, double global_resolution_s,
                                              T2HistogramOptions options) {
  UMBRA_RETURN_IF_ERROR(options.Validate());
  if (format.is_t3()) return InvalidArgumentError(fmt::format("{} records are not T2 records", format.name));
  if (!(global_resolution_s > 0))
    return InvalidArgumentError("T2 histogram: global resolution must be positive");
  T2Histogrammer h(format);
  h.global_resolution_s_ = global_resolution_s;
  h.bin_width_s_ = options.bin_width_s > 0 ? options.bin_width_s : global_resolution_s;
  h.scale_ = global_resolution_s / h.bin_width_s_;
  h.offset_ = options.window_start_s / h.bin_width_s_;
  const int n = kMaxChannel + 1;
  if (options.stop_channels.empty()) {
    for (int c = 0; c < n; ++c) {
      if (options.mode == T2HistogramMode::kInterArrival || c != options.start_channel)
        h.channels_.push_back(c);
    }
  } else {
    h.channels_ = options.stop_channels;
  }
  h.slot_.assign(n, -1);
  for (size_t s = 0; s < h.channels_.size(); ++s)
    h.slot_[static_cast<size_t>(h.channels_[s])] = static_cast<int>(s);
  h.armed_.assign(n, 0);
  h.last_time_.assign(n, 0);
  h.seen_.assign(n, 0);
  h.options_ = std::move(options);
  if (h.options_.points.delimiter != PointDelimiter::kMarker) h.NextPoint();
  UMBRA_RETURN_IF_ERROR(h.point_status_);
  return h;
}

std::uint64_t T2Histogrammer::Boundary(std::int64_t point) const {
  const PointOptions& p = options_.points;
  return static_cast<std::uint64_t>(
      std::ceil((p.start_s + static_cast<double>(point) * p.dwell_s) / global_resolution_s_ - 1e-9));
}

void T2Histogrammer::NextPoint() {
  open_ = false;
  if (!point_status_.ok()) return;
  const PointOptions& p = options_.points;
  if (p.max_points > 0 && points_ >= p.max_points) return;
  const size_t per_point = channels_.size() * static_cast<size_t>(options_.bins);
  const std::uint64_t bytes = static_cast<std::uint64_t>(points_ + 1) * per_point * sizeof(std::uint32_t);
  if (bytes > p.max_storage_bytes) {
    point_status_ = InvalidArgumentError(
        fmt::format("T2 histogram: more than {} bytes of histograms after {} points (a corrupt stream, or "
                    "too many points)",
                    p.max_storage_bytes, points_));
    return;
  }
  counts_.resize(counts_.size() + per_point, 0);
  ++points_;
  open_ = true;
  photons_left_ = p.photons_per_point;
  if (p.delimiter == PointDelimiter::kSchedule) next_boundary_ = Boundary(points_);
}

void T2Histogrammer::Count(int slot, std::uint64_t diff) {
  const double x = static_cast<double>(diff) * scale_ - offset_ + 1e-9;
  if (!open_) {
    ++summary_.unassigned;
  } else if (x >= 0 && x < options_.bins) {
    const size_t point = static_cast<size_t>(points_ - 1) * channels_.size() + static_cast<size_t>(slot);
    ++counts_[point * options_.bins + static_cast<size_t>(x)];
    ++summary_.counted;
  } else {
    ++summary_.out_of_window;
  }
}

void T2Histogrammer::OnEvent(int channel, std::uint64_t time) {
  ++summary_.events;
  if (options_.points.delimiter == PointDelimiter::kSchedule) {
    while (open_ && time >= next_boundary_) NextPoint();
  }
  if (channel < 0 || channel > kMaxChannel) return;
  const int slot = slot_[static_cast<size_t>(channel)];
  switch (options_.mode) {
    case T2HistogramMode::kInterArrival:
      if (slot >= 0 && seen_[channel]) Count(slot, time - last_time_[channel]);
      seen_[channel] = 1;
      last_time_[channel] = time;
      break;
    case T2HistogramMode::kSinceStart:
    case T2HistogramMode::kStartStop:
      if (channel == options_.start_channel) {
        have_start_ = true;
        last_start_ = time;
        std::fill(armed_.begin(), armed_.end(), 1);
        return;
      }
      if (slot < 0 || !have_start_) break;
      if (options_.mode == T2HistogramMode::kStartStop) {
        if (!armed_[channel]) break;
        armed_[channel] = 0;
      }
      // Markers and photons can arrive marginally out of order; a stop before its start is skipped.
      if (time >= last_start_) Count(slot, time - last_start_);
      break;
  }
  // A photon-count point closes after that many photons of the histogrammed channels, counted or not.
  if (slot >= 0 && options_.points.delimiter == PointDelimiter::kPhotonCount && open_ && --photons_left_ == 0)
    NextPoint();
}

Status T2Histogrammer::Feed(std::span<const std::uint32_t> records) {
  const size_t used = decoder_.Decode(records, [this](const tttr::Event& e) {
    switch (e.kind) {
      case tttr::RecordKind::kPhoton:
      case tttr::RecordKind::kSync:
        OnEvent(e.channel, e.time);
        break;
      case tttr::RecordKind::kMarker:
        ++summary_.markers;
        if (options_.points.delimiter == PointDelimiter::kMarker && (e.markers & options_.points.marker_mask))
          NextPoint();
        break;
      default:
        break;
    }
  });
  summary_.records += used;
  summary_.overflows = decoder_.overflows();
  UMBRA_RETURN_IF_ERROR(point_status_);
  if (used < records.size()) {
    failed_record_ = summary_.records;
    return FormatError(fmt::format("record {}: 0x{:08x} is not a valid {} record", failed_record_,
                                   records[used], decoder_.format().name));
  }
  return Status::Ok();
}

std::span<const std::uint32_t> T2Histogrammer::histogram(std::int64_t point, int channel) const {
  if (channel < 0 || channel > kMaxChannel || slot_[static_cast<size_t>(channel)] < 0) return {};
  if (point < 0 || point >= points_) return {};
  const size_t index = static_cast<size_t>(point) * channels_.size() +
                       static_cast<size_t>(slot_[static_cast<size_t>(channel)]);
  return {counts_.data() + index * options_.bins, static_cast<size_t>(options_.bins)};
}

}  // namespace umbra::acquisition
