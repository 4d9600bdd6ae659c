#include "acquisition/stream_histogrammer.h"

namespace umbra::acquisition {

Result<StreamHistogrammer> StreamHistogrammer::Create(const tttr::RecordFormat& format,
                                                      double global_resolution_s, double resolution_s,
                                                      const StreamHistogramOptions& options) {
  StreamHistogrammer h;
  if (format.is_t3()) {
    T3HistogramOptions t3;
    t3.bins = options.bins;
    t3.bin_width_s = options.bin_width_s;
    t3.window_start_s = options.window_start_s;
    if (options.channel >= 0) t3.channels = {options.channel};
    t3.points = options.points;
    UMBRA_ASSIGN_OR_RETURN(T3Histogrammer made,
                           T3Histogrammer::Create(format, global_resolution_s, resolution_s, t3));
    h.t3_.emplace(std::move(made));
  } else {
    T2HistogramOptions t2;
    t2.mode = T2HistogramMode::kSinceStart;
    t2.start_channel = 0;  // the sync
    if (options.channel >= 0) t2.stop_channels = {options.channel};
    t2.bins = options.bins;
    t2.bin_width_s = options.bin_width_s;
    t2.window_start_s = options.window_start_s;
    t2.points = options.points;
    UMBRA_ASSIGN_OR_RETURN(T2Histogrammer made, T2Histogrammer::Create(format, global_resolution_s, t2));
    h.t2_.emplace(std::move(made));
  }
  return h;
}

Status StreamHistogrammer::Feed(std::span<const std::uint32_t> records) {
  return t3_ ? t3_->Feed(records) : t2_->Feed(records);
}

void StreamHistogrammer::Finish() {
  if (t3_) t3_->Finish();
}

void StreamHistogrammer::AddCounts(std::int64_t point, std::span<std::uint32_t> out) const {
  auto add = [&](std::span<const std::uint32_t> counts) {
    for (size_t b = 0; b < counts.size() && b < out.size(); ++b) out[b] += counts[b];
  };
  if (t3_) {
    add(t3_->histogram(point, 0));
    return;
  }
  for (int channel : t2_->channels()) add(t2_->histogram(point, channel));
}

}  // namespace umbra::acquisition
