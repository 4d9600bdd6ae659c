#include "recon/diagnose/forward_model.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/units.h"
#include "sim/sensor_response.h"
#include "sim/transient_renderer.h"

namespace umbra::recon::diagnose {

Status RenderAccuracy::Validate() const {
  if (!(path_tolerance_bins > 0.0) || !(size_tolerance > 0.0))
    return InvalidArgumentError("diagnose: render tolerances must be positive");
  return Status::Ok();
}

Result<ForwardData> PrepareForwardData(const Capture& capture, const Mesh& mesh,
                                       const RenderAccuracy& accuracy) {
  UMBRA_RETURN_IF_ERROR(accuracy.Validate());
  ForwardData d;
  d.time = capture.time;
  d.base = capture.sensor_model.value_or(SensorModel{});
  d.measurements = capture.num_measurements();
  const size_t n = static_cast<size_t>(d.measurements) * d.time.bins;
  if (!d.base.gain.empty() && d.base.gain.size() != static_cast<size_t>(d.measurements))
    return InvalidArgumentError(
        "diagnose: the capture's sensor model has a gain per point of the wrong size");
  if (!d.base.time_offset_ps.empty() && d.base.time_offset_ps.size() != static_cast<size_t>(d.measurements))
    return InvalidArgumentError("diagnose: the capture's sensor model has time offsets of the wrong size");
  const GridSize g = capture.geometry.sensor_grid;
  if (g.count() == d.measurements) {
    d.grid_nx = g.nx;
    d.grid_ny = g.ny;
  } else {
    d.grid_ny = d.measurements;
  }
  d.context.bin_width_ps = SecondsToPicoseconds(d.time.bin_width_s);
  d.context.measurements = d.measurements;
  d.context.scan_position.assign(d.measurements, 0.0);
  d.context.row.assign(d.measurements, 0);
  if (d.grid_nx > 1)
    for (int m = 0; m < d.measurements; ++m) d.context.row[m] = m % d.grid_ny;
  const int steps = std::max(d.measurements - 1, 1);
  if (capture.acquisition_order.size() == static_cast<size_t>(d.measurements)) {
    for (int k = 0; k < d.measurements; ++k)
      d.context.scan_position[capture.acquisition_order[k]] = static_cast<double>(k) / steps;
  } else {
    for (int m = 0; m < d.measurements; ++m) d.context.scan_position[m] = static_cast<double>(m) / steps;
  }
  d.counts.resize(n);
  if (capture.has_raw_counts()) {
    std::copy(capture.raw_counts.begin(), capture.raw_counts.end(), d.counts.begin());
  } else {
    std::copy(capture.histograms.begin(), capture.histograms.end(), d.counts.begin());
  }
  for (double& k : d.counts) k = std::max(k, 0.0);

  d.scene = {mesh, capture.geometry};
  d.accuracy = accuracy;
  UMBRA_ASSIGN_OR_RETURN(d.transport, RenderTransport(d.scene, d.time, accuracy));
  if (!(std::accumulate(d.transport.begin(), d.transport.end(), 0.0) > 0.0))
    return InvalidArgumentError("diagnose: the scene sends no light into the capture's time window");
  return d;
}

Result<std::vector<double>> RenderTransport(const RenderScene& scene, const TimeAxis& time,
                                            const RenderAccuracy& accuracy) {
  Capture render = Capture::Zeros(scene.geometry, time);
  sim::RenderOptions ro;
  ro.path_tolerance_bins = accuracy.path_tolerance_bins;
  ro.size_tolerance = accuracy.size_tolerance;
  ro.visibility = accuracy.visibility;
  ro.float_kernel = false;
  UMBRA_RETURN_IF_ERROR(sim::RenderTransients(scene.mesh, ro, &render));
  return std::vector<double>(render.histograms.begin(), render.histograms.end());
}

namespace {

void PredictWhole(const ForwardData& data, const SensorModel& model, double scale, int m,
                  std::span<double> out, std::span<const double> transport) {
  const std::span<const double> t =
      transport.empty()
          ? data.transport_of(m)
          : transport.subspan(static_cast<size_t>(m) * data.time.bins, static_cast<size_t>(data.time.bins));
  std::vector<float> intensity(t.size());
  for (size_t b = 0; b < t.size(); ++b) intensity[b] = static_cast<float>(scale * t[b]);
  sim::ExpectedCounts(model, data.time, m, intensity, /*convolve_irf=*/true, out);
}

}  // namespace

void Predict(const ForwardData& data, const SensorModel& model, double scale, int m, std::span<double> out,
             std::span<const double> transport) {
  const double bw_ns = data.context.bin_width_ps * 1e-3;
  const double f = model.dead_time_ns / bw_ns;
  const double lo = std::floor(f), frac = f - lo;
  if (model.dead_time_ns <= 0.0 || frac < 1e-9) {
    PredictWhole(data, model, scale, m, out, transport);
    return;
  }
  // sim's dead time is ceil(dead / bin) whole bins: blend lo and lo + 1 bins.
  SensorModel a = model, b = model;
  a.dead_time_ns = lo > 0.0 ? (lo - 0.5) * bw_ns : 0.0;
  b.dead_time_ns = (lo + 0.5) * bw_ns;
  std::vector<double> other(out.size());
  PredictWhole(data, a, scale, m, out, transport);
  PredictWhole(data, b, scale, m, other, transport);
  for (size_t i = 0; i < out.size(); ++i) out[i] = (1.0 - frac) * out[i] + frac * other[i];
}

SensorModel ApplyEffects(const ForwardData& data, std::span<const Effect* const> effects,
                         std::span<const std::vector<double>> params) {
  SensorModel model = data.base;
  for (size_t i = 0; i < effects.size(); ++i) effects[i]->Apply(params[i], data.context, &model);
  return model;
}

double BinDeviance(double k, double lambda) {
  lambda = std::max(lambda, 1e-300);
  const double d = k > 0.0 ? 2.0 * (lambda - k + k * std::log(k / lambda)) : 2.0 * lambda;
  return std::max(d, 0.0);
}

double DevianceResidual(double k, double lambda) {
  const double r = std::sqrt(BinDeviance(k, lambda));
  return k >= lambda ? r : -r;
}

std::vector<double> PredictAll(const ForwardData& data, const SensorModel& model, double scale,
                               std::span<const double> transport) {
  std::vector<double> out(data.counts.size());
  const size_t n = data.time.bins;
#pragma omp parallel for schedule(dynamic, 4)
  for (int m = 0; m < data.measurements; ++m)
    Predict(data, model, scale, m, {out.data() + m * n, n}, transport);
  return out;
}

double TotalDeviance(const ForwardData& data, std::span<const double> predicted) {
  double d = 0.0;
  for (size_t i = 0; i < predicted.size(); ++i) d += BinDeviance(data.counts[i], predicted[i]);
  return d;
}

}  // namespace umbra::recon::diagnose
