#include "acquisition/point_histogrammer.h"

#include <optional>

#include "acquisition/t2_histogrammer.h"
#include "acquisition/t3_histogrammer.h"
#include "core/units.h"

namespace umbra::acquisition {

struct PointHistogrammer::Impl {
  std::optional<T3Histogrammer> t3;
  std::optional<T2Histogrammer> t2;
  int bins = 0;
};

namespace {

PointOptions OnePoint(const ScanPlan& plan) {
  PointOptions p;
  if (plan.dwell_s) {
    p.delimiter = PointDelimiter::kSchedule;
    p.dwell_s = *plan.dwell_s;
  } else {
    p.delimiter = PointDelimiter::kPhotonCount;
    p.photons_per_point = *plan.photons_per_point;
  }
  p.max_points = 1;
  return p;
}

}  // namespace

PointHistogrammer::PointHistogrammer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PointHistogrammer::PointHistogrammer(PointHistogrammer&&) noexcept = default;
PointHistogrammer& PointHistogrammer::operator=(PointHistogrammer&&) noexcept = default;
PointHistogrammer::~PointHistogrammer() = default;

Result<PointHistogrammer> PointHistogrammer::Create(const tttr::RecordFormat& format,
                                                    double global_resolution_s, double resolution_s,
                                                    const ScanPlan& plan) {
  auto impl = std::make_unique<Impl>();
  impl->bins = plan.bins;
  if (format.is_t3()) {
    T3HistogramOptions h;
    h.bins = plan.bins;
    h.bin_width_s = PicosecondsToSeconds(plan.bin_width_ps);
    h.window_start_s = PicosecondsToSeconds(plan.window_start_ps);
    if (plan.channel >= 0) h.channels = {plan.channel};
    h.points = OnePoint(plan);
    UMBRA_ASSIGN_OR_RETURN(T3Histogrammer t3,
                           T3Histogrammer::Create(format, global_resolution_s, resolution_s, h));
    impl->t3.emplace(std::move(t3));
  } else {
    T2HistogramOptions h;
    h.mode = T2HistogramMode::kSinceStart;
    h.start_channel = 0;  // the sync
    if (plan.channel >= 0) h.stop_channels = {plan.channel};
    h.bins = plan.bins;
    h.bin_width_s = PicosecondsToSeconds(plan.bin_width_ps);
    h.window_start_s = PicosecondsToSeconds(plan.window_start_ps);
    h.points = OnePoint(plan);
    UMBRA_ASSIGN_OR_RETURN(T2Histogrammer t2, T2Histogrammer::Create(format, global_resolution_s, h));
    impl->t2.emplace(std::move(t2));
  }
  return PointHistogrammer(std::move(impl));
}

Status PointHistogrammer::Feed(std::span<const std::uint32_t> records) {
  return impl_->t3 ? impl_->t3->Feed(records) : impl_->t2->Feed(records);
}

bool PointHistogrammer::finished() const {
  return (impl_->t3 ? impl_->t3->finished_points() : impl_->t2->finished_points()) >= 1;
}

std::vector<std::uint32_t> PointHistogrammer::counts() const {
  if (impl_->t3) {
    const auto h = impl_->t3->histogram(0, 0);
    return {h.begin(), h.end()};
  }
  std::vector<std::uint32_t> sum(static_cast<size_t>(impl_->bins), 0);
  for (int channel : impl_->t2->channels()) {
    const auto h = impl_->t2->histogram(0, channel);
    for (size_t b = 0; b < h.size() && b < sum.size(); ++b) sum[b] += h[b];
  }
  return sum;
}

std::uint64_t PointHistogrammer::counted() const {
  return impl_->t3 ? impl_->t3->summary().counted : impl_->t2->summary().counted;
}

}  // namespace umbra::acquisition
