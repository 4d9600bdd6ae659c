#include "recon/synthesis/sensor_estimate.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>

#include "core/median.h"
#include "core/wall_legs.h"
#include "recon/diagnose/effect_fit.h"
#include "recon/diagnose/forward_model.h"
#include "recon/diagnose/reduce_capture.h"
#include "recon/synthesis/synthesis_objective.h"

namespace umbra::recon::synthesis {

const char* SensorEstimateModeName(SensorEstimateMode mode) {
  switch (mode) {
    case SensorEstimateMode::kNone:
      return "none";
    case SensorEstimateMode::kBackground:
      return "background";
    case SensorEstimateMode::kFull:
      return "full";
  }
  return "?";
}

Result<SensorEstimate> EstimateBackground(const Capture& capture) {
  const int bins = capture.time.bins, nm = capture.num_measurements();
  if (bins < 2 || nm < 1 || capture.histograms.size() != static_cast<size_t>(bins) * nm)
    return InvalidArgumentError("synthesis: the sensor estimate needs a capture with at least two bins");
  const int width = 2 * std::max(1, bins / 64), windows = bins / width;
  // Per window, the counts of its even and of its odd bins, summed over the measurements.
  std::vector<double> even(windows, 0.0), odd(windows, 0.0);
  for (int m = 0; m < nm; ++m) {
    const auto h = capture.histogram(m);
    for (int b = 0; b < windows * width; ++b) (b % 2 == 0 ? even : odd)[b / width] += h[b];
  }
  // The windows whose even bins hold at most `limit` counts: the background is the median of their odd
  // bins' means (robust to the few the selection lets in with a little light).
  std::vector<int> dark;
  const auto background_below = [&](double limit) {
    dark.clear();
    std::vector<double> counts;
    for (int w = 0; w < windows; ++w)
      if (even[w] <= limit) dark.push_back(w), counts.push_back(odd[w]);
    return Median(std::move(counts)) / ((width / 2) * nm);
  };
  const double darkest = *std::min_element(even.begin(), even.end());
  const double first = background_below(darkest + 2.0 * std::sqrt(std::max(darkest, 1.0)));
  // Then every window consistent with that background (within two Poisson sigmas), the darkest always.
  const double expected = first * (width / 2) * nm;
  const double background =
      background_below(std::max(darkest, expected + 2.0 * std::sqrt(std::max(expected, 1.0))));

  // The spread over the measurements, on all bins of the light-free windows.
  std::vector<double> per_point(nm, 0.0);
  for (int m = 0; m < nm; ++m) {
    const auto h = capture.histogram(m);
    for (int w : dark)
      for (int b = w * width; b < (w + 1) * width; ++b) per_point[m] += h[b];
  }
  const double n = static_cast<double>(dark.size()) * width;
  double mean = 0, var = 0;
  for (double c : per_point) mean += c / nm;
  for (double c : per_point) var += (c - mean) * (c - mean) / std::max(1, nm - 1);
  std::vector<double> sorted = per_point;
  std::sort(sorted.begin(), sorted.end());
  const auto quantile = [&](double q) { return sorted[static_cast<size_t>(q * (nm - 1))] / n; };

  SensorEstimate e;
  e.model = SensorModel::Ideal();
  e.model.background_counts_per_bin = background;
  e.report = {
      {"background_counts_per_native_bin", background},
      {"background_how",
       fmt::format("darkest stretch of the capture (all bins, before gating): {} of {} windows of {} native "
                   "bins whose even bins are within 2 Poisson sigmas of a flat background (measured on their "
                   "odd bins)",
                   dark.size(), windows, width)},
      {"background_per_measurement",
       {{"p05", quantile(0.05)},
        {"median", quantile(0.5)},
        {"p95", quantile(0.95)},
        {"dispersion_index", mean > 0 ? var / mean : 0.0}}}};
  return e;
}

namespace {

constexpr double kBaseSigmaPs = 1.0;  // the fit's base jitter, below any bin: temporal_blur widens it

// The first bin the objective keeps for every measurement (SynthesisObjective's gate, BinEndsBeforeGate).
int FirstBinAfterGate(const Capture& c, double gate_m) {
  int first = 0;
  for (int m = 0; m < c.num_measurements(); ++m) {
    const double legs = WallLegsInTime(c.geometry, c.time, m);
    int b = 0;
    while (b < c.time.bins && BinEndsBeforeGate(c.time, legs, b, gate_m)) ++b;
    first = std::max(first, b);
  }
  return first;
}

}  // namespace

Result<SensorEstimate> FitResponse(const Capture& capture, const Mesh& surface,
                                   const SensorEstimate& background, const ResponseFitOptions& options) {
  using namespace diagnose;
  // At most about 16 x 16 points: the response is one for all of them.
  const GridSize g = capture.geometry.sensor_grid;
  const bool grid = g.count() == capture.num_measurements() && capture.geometry.laser_grid == g &&
                    (capture.geometry.is_confocal() || capture.geometry.layout == ScanLayout::kPairList);
  ReduceOptions ro;
  ro.point_step = grid ? std::max(1, std::min(g.nx, g.ny) / 16) : 1;
  ro.time_downsample = std::max(1, options.time_downsample);
  ro.first_bin = FirstBinAfterGate(capture, options.gate_m);
  Capture plain = capture;  // the reduction carries the capture's model; the fit's base is set below
  plain.sensor_model.reset();
  UMBRA_ASSIGN_OR_RETURN(Capture reduced, ReduceCapture(plain, ro));
  // The fit's base: a Gaussian of 1 ps, widened by temporal_blur/gaussian (sigma^2 = 1 + x^2 ps^2, started
  // at SensorModel's default 60 ps FWHM, O'Toole 2018's system jitter), no background, no offset.
  const SensorModel default_model;
  SensorModel base;
  base.irf.sigma_ps = kBaseSigmaPs;
  base.dark_count_rate_hz = 0;
  base.background_counts_per_bin = 0;
  reduced.sensor_model = base;
  UMBRA_ASSIGN_OR_RETURN(ForwardData data, PrepareForwardData(reduced, surface, RenderAccuracy{}));

  std::vector<std::unique_ptr<Effect>> all = MakeSensorEffects();
  std::vector<const Effect*> effects;  // in MakeSensorEffects' order: width, tail, offset, background
  const auto wanted = [&](const Effect& e) {
    return (e.name() == "temporal_blur" && (e.variant() == "gaussian" || e.variant() == "tail_fraction")) ||
           (e.name() == "time_offset" && e.variant() == "global" && options.fit_offset) ||
           e.name() == "background";
  };
  for (const auto& e : all)
    if (wanted(*e)) effects.push_back(e.get());
  if (effects.size() != (options.fit_offset ? 4u : 3u) || effects[0]->variant() != "gaussian" ||
      effects[1]->variant() != "tail_fraction")
    return InternalError(
        "synthesis: the diagnosis' temporal_blur, time_offset or background effect is missing");
  const double b0 = background.model.background_counts_per_bin * ro.time_downsample;
  const double sigma0 =
      std::sqrt(std::max(0.0, std::pow(default_model.irf.sigma_ps, 2) - kBaseSigmaPs * kBaseSigmaPs));
  std::vector<std::vector<double>> initial = {{sigma0}, {}};
  if (options.fit_offset) initial.push_back({0.0, 0.0});
  initial.push_back({b0});
  FitOptions fo;
  fo.threads = options.threads;
  UMBRA_ASSIGN_OR_RETURN(const FitSummary fit, FitEffects(data, effects, initial, fo));
  SensorModel model = FittedModel(data, effects, fit, AlbedoNuisance{});
  // The global offset is the IRF's (the renderer's kernel shifts it, as a stated model's); the reduced
  // capture's per-point offsets (and the fit's row alternation, on the reduced grid's rows) are not carried.
  model.time_offset_ps.clear();
  if (options.fit_offset) model.irf.offset_ps = fit.params[2][0];

  // The deviance of the start (SensorModel's default response, the darkest stretch's background).
  SensorModel start = default_model;
  start.dark_count_rate_hz = 0;
  start.background_counts_per_bin = b0;
  const double start_deviance = TotalDeviance(data, PredictAll(data, start, ClosedFormScale(data, start)));

  SensorEstimate e;
  e.model = model;
  e.model.background_counts_per_bin = model.background_counts_per_bin / ro.time_downsample;
  e.report = {
      {"irf", SensorModelToJson(e.model)["irf"]},
      {"sigma_ps", e.model.irf.sigma_ps},
      {"tail_fraction", fit.params[1][0]},
      {"tail_ps", fit.params[1][1]},
      {"offset_ps", e.model.irf.offset_ps},
      {"response_background_counts_per_native_bin", e.model.background_counts_per_bin},
      {"response_how",
       fmt::format(
           "diagnose's temporal_blur/gaussian (the jitter's width) and tail_fraction, {}background fitted "
           "(FitEffects, {} iterations{}) on the given surface ({} triangles) over {} points every {} of the "
           "grid, {} bins of {} native from bin {}",
           options.fit_offset ? "time_offset/global, " : "", fit.iterations,
           fit.converged ? "" : ", not converged", surface.num_faces(), reduced.num_measurements(),
           ro.point_step, reduced.time.bins, ro.time_downsample, ro.first_bin)},
      {"deviance_start", start_deviance},
      {"deviance_fitted", fit.deviance}};
  if (options.fit_offset) e.report["row_alternation_ps"] = fit.params[2][1];
  return e;
}

}  // namespace umbra::recon::synthesis
