#include "acquisition/ptu_capture.h"

#include <fmt/format.h>
#include <vector>

#include "acquisition/ptu_file.h"
#include "acquisition/stream_histogrammer.h"

namespace umbra::acquisition {
namespace {

constexpr int kDefaultT2Bins = 4096;

// Feeds every record of `reader` to `h`, turning its errors into "FILE: byte OFFSET: ..." messages.
Status FeedAll(PtuReader& reader, StreamHistogrammer& h, size_t chunk) {
  std::vector<std::uint32_t> buffer(chunk);
  for (;;) {
    UMBRA_ASSIGN_OR_RETURN(const size_t n, reader.Read(buffer));
    if (n == 0) return Status::Ok();
    const Status s = h.Feed(std::span<const std::uint32_t>(buffer.data(), n));
    if (!s.ok()) {
      return FormatError(fmt::format("{}: byte {}: {}", reader.info().path,
                                     reader.info().record_offset(h.failed_record()), s.message()));
    }
  }
}

// How the plan splits a recorded stream into its `steps` points.
PointOptions PlanPoints(const ScanPlan& plan, size_t steps) {
  PointOptions p;
  p.delimiter = plan.points_from;
  p.marker_mask = plan.marker_mask;
  p.dwell_s = plan.dwell_s.value_or(0.0);
  p.photons_per_point = plan.photons_per_point.value_or(0);
  p.max_points = static_cast<std::int64_t>(steps);
  return p;
}

}  // namespace

Status PtuCaptureOptions::Validate() const {
  if (plan) UMBRA_RETURN_IF_ERROR(plan->Validate());
  if (bins < 0) return InvalidArgumentError("bins must be >= 0");
  if (!(bin_width_ps >= 0)) return InvalidArgumentError("bin width must be >= 0");
  if (channel < -1 || channel > 64)
    return InvalidArgumentError(fmt::format("channel {} out of range", channel));
  if (chunk_records == 0) return InvalidArgumentError("chunk_records must be positive");
  return Status::Ok();
}

Result<Capture> HistogramPtu(const std::string& path, const PtuCaptureOptions& options) {
  UMBRA_RETURN_IF_ERROR(options.Validate());
  UMBRA_ASSIGN_OR_RETURN(auto reader, PtuReader::Open(path));
  const PtuInfo& info = reader->info();
  const ScanPlan* plan = options.plan ? &*options.plan : nullptr;
  const int channel = plan ? plan->channel : options.channel;
  const double window_start_s = (plan ? plan->window_start_ps : options.window_start_ps) * 1e-12;

  ScanGeometry geometry = ScanGeometry::ConfocalGrid({1, 1}, 0.0);
  std::vector<std::int32_t> order = {0};
  if (plan) {
    UMBRA_ASSIGN_OR_RETURN(geometry, ScanPlanGeometry(*plan));
    order = MeasurementOrder(*plan);
  }
  Capture capture;
  nlohmann::json provenance = {{"source_file", path},
                               {"source_format", "ptu"},
                               {"record_type", tttr::RecordTypeHex(info.format.code)},
                               {"record_format", info.format.name},
                               {"records", info.num_records}};

  StreamHistogramOptions h;
  h.bins = plan ? plan->bins : options.bins;
  if (!info.is_t3() && h.bins <= 0) h.bins = kDefaultT2Bins;
  h.bin_width_s = (plan ? plan->bin_width_ps : options.bin_width_ps) * 1e-12;
  h.window_start_s = window_start_s;
  h.channel = channel;
  if (plan) h.points = PlanPoints(*plan, order.size());
  UMBRA_ASSIGN_OR_RETURN(
      StreamHistogrammer hist,
      StreamHistogrammer::Create(info.format, info.global_resolution_s, info.resolution_s, h));
  UMBRA_RETURN_IF_ERROR(FeedAll(*reader, hist, options.chunk_records));
  hist.Finish();
  capture = Capture::Zeros(geometry, TimeAxis{hist.bins(), hist.bin_width_s(), window_start_s, true});
  capture.raw_counts.assign(capture.histograms.size(), 0);
  const std::int64_t points =
      std::min<std::int64_t>(hist.recorded_points(), static_cast<std::int64_t>(order.size()));
  for (std::int64_t p = 0; p < points; ++p) {
    hist.AddCounts(p, std::span<std::uint32_t>(capture.raw_counts)
                          .subspan(static_cast<size_t>(order[static_cast<size_t>(p)]) * hist.bins(),
                                   static_cast<size_t>(hist.bins())));
  }
  if (const T3Histogrammer* t3 = hist.t3()) {
    const HistogramSummary& s = t3->summary();
    provenance["points_recorded"] = hist.recorded_points();
    provenance["points_expected"] = order.size();
    provenance["photons"] = s.photons;
    provenance["photons_counted"] = s.counted;
    provenance["photons_out_of_window"] = s.out_of_window;
    provenance["photons_unassigned"] = s.unassigned;
  } else {
    const T2HistogramSummary& s = hist.t2()->summary();
    if (plan) {
      provenance["points_recorded"] = hist.recorded_points();
      provenance["points_expected"] = order.size();
      provenance["photons_unassigned"] = s.unassigned;
    }
    provenance["photons_out_of_window"] = s.out_of_window;
    provenance["t2_start_channel"] = 0;
    provenance["t2_mode"] = T2HistogramModeName(T2HistogramMode::kSinceStart);
    provenance["photons_counted"] = s.counted;
  }
  if (plan) {
    capture.acquisition_order = std::move(order);
    provenance["scan_plan"] = plan->ToJson();
  }
  capture.HistogramsFromRawCounts();
  capture.provenance = std::move(provenance);
  UMBRA_RETURN_IF_ERROR(capture.Validate());
  return capture;
}

Result<Capture> PtuToCapture(const std::string& path, const std::string& plan_path) {
  PtuCaptureOptions options;
  if (!plan_path.empty()) {
    UMBRA_ASSIGN_OR_RETURN(options.plan, ReadScanPlan(plan_path));
  }
  return HistogramPtu(path, options);
}

}  // namespace umbra::acquisition
