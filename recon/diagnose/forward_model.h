// The diagnosis' forward model: the capture's transport rendered once (three-bounce, unit scale) and the
// sensor response of sim/sensor_response.h on top, with a global scale (photons per unit transport) and a
// SensorModel that effects may change. Poisson deviance measures the fit.
#pragma once

#include <span>
#include <vector>

#include "core/capture.h"
#include "core/mesh.h"
#include "core/sensor_model.h"
#include "core/status.h"
#include "core/time_axis.h"
#include "recon/diagnose/effect.h"

namespace umbra::recon::diagnose {

struct RenderAccuracy {
  // Element tolerances of the renderer (sim/transient_renderer.h), finer than its defaults so that the
  // discretisation error stays well below the Poisson noise.
  double path_tolerance_bins = 0.1;
  double size_tolerance = 0.02;
  bool visibility = false;
  Status Validate() const;
};

struct ForwardData {
  TimeAxis time;
  RenderScene scene;  // the nominal scene the transport was rendered from (transport effects change it)
  RenderAccuracy accuracy;
  SensorModel base;  // the capture's sensor model (defaults where the file has none)
  EffectContext context;
  int measurements = 0;
  // Measurement m sits at column m / grid_ny, row m % grid_ny of the scan grid (x-major, as ScanGeometry;
  // a list of points is one column).
  int grid_nx = 1, grid_ny = 1;
  std::vector<double> transport;  // rendered, unit scale, measurement-major (measurements x time.bins)
  std::vector<double> counts;     // recorded counts, same layout

  std::span<const double> transport_of(int m) const {
    return {transport.data() + static_cast<size_t>(m) * time.bins, static_cast<size_t>(time.bins)};
  }
  std::span<const double> counts_of(int m) const {
    return {counts.data() + static_cast<size_t>(m) * time.bins, static_cast<size_t>(time.bins)};
  }
};

// Renders `mesh` on the capture's geometry and time axis and collects the recorded counts (raw counts
// where present, else the float histograms). Errors name `source`.
Result<ForwardData> PrepareForwardData(const Capture& capture, const Mesh& mesh,
                                       const RenderAccuracy& accuracy);

// The transport of `scene` on the capture's time axis (unit scale, measurement-major), rendered with
// `accuracy` as PrepareForwardData does.
Result<std::vector<double>> RenderTransport(const RenderScene& scene, const TimeAxis& time,
                                            const RenderAccuracy& accuracy);

// Expected counts of measurement m for `model` and `scale` (sim::ExpectedCounts; a dead time between whole
// bins is interpolated between its neighbouring whole-bin dead times so the model is continuous in it).
// `transport`: measurement-major like data.transport (which is used when it is empty).
void Predict(const ForwardData& data, const SensorModel& model, double scale, int m, std::span<double> out,
             std::span<const double> transport = {});

// The base model changed by `effects` with their parameters (in order).
SensorModel ApplyEffects(const ForwardData& data, std::span<const Effect* const> effects,
                         std::span<const std::vector<double>> params);

// Poisson deviance of one bin: 2 (lambda - k + k log(k / lambda)); and its signed square root.
double BinDeviance(double k, double lambda);
double DevianceResidual(double k, double lambda);

// Predicted counts of every measurement, and their total deviance against the counts.
std::vector<double> PredictAll(const ForwardData& data, const SensorModel& model, double scale,
                               std::span<const double> transport = {});
double TotalDeviance(const ForwardData& data, std::span<const double> predicted);

}  // namespace umbra::recon::diagnose
