// A sensor response for captures that state none (real LCT and galvo recordings): without one, synthesis
// renders a delta response and a background of only its objective's floor, and buys the light the model
// lacks (ambient counts before the returns, the detector's slow tail after them) with surface that is not
// there (docs/synthesis.md, Real data). Both parts are estimated from the capture itself:
//   - the background: counts per native bin of the capture's darkest stretch of time (EstimateBackground);
//   - the response: the IRF's jitter width, slow tail and offset and the background fitted by maximum
//     likelihood on a surface the fit already has (FitResponse), with the diagnosis' own effects
//     (recon/diagnose: temporal_blur in its gaussian and tail_fraction forms, time_offset in its global
//     form and background, FitEffects on a reduced capture), so the estimate is a
//     core/sensor_model.h SensorModel that the objective renders through the renderer's IRF convolution as it
//     does a stated one: no second model of the detector.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/capture.h"
#include "core/mesh.h"
#include "core/sensor_model.h"
#include "core/status.h"

namespace umbra::recon::synthesis {

// What synthesis estimates when the capture states no sensor model (SynthesisOptions::sensor_estimate).
enum class SensorEstimateMode {
  kNone,        // a delta response and the objective's floor (as before)
  kBackground,  // a delta response and the estimated background
  kFull,        // the background, then the response fitted on the seed surface and the first level's
};
const char* SensorEstimateModeName(SensorEstimateMode mode);

struct SensorEstimate {
  SensorModel model;      // per native bin of the capture (no dark counts: the background holds them)
  nlohmann::json report;  // what was estimated, the values and how (report.json -> sensor_estimate)
};

// The background: the capture's histograms summed over measurements, cut into windows of W native bins
// (W = bins / 32, even, at least 2); the windows whose even bins hold no more than a flat background's
// count plus two Poisson sigmas are light-free (that background first from the darkest window's, then from
// the windows so found), and the background is the median over them of their odd bins' mean count
// (selecting on one half and measuring on the other keeps the selection's noise out of the value; the
// median, the few windows let in with a little light).
// Taken over the whole native time axis, before any gate or downsampling. The model: SensorModel::Ideal()
// with that background. The report adds the per-measurement spread over the same bins (a dispersion index
// of 1 is Poisson noise about one background; the objective holds one background for all measurements).
Result<SensorEstimate> EstimateBackground(const Capture& capture);

struct ResponseFitOptions {
  double gate_m = 0;        // bins the objective gates are left out (the direct return)
  int time_downsample = 1;  // bins of the fit: the objective's finest
  int threads = 0;
  // Fit diagnose's time_offset (global form) too. On a surface the fit placed itself the offset trades with
  // the surface's depth (the fit has already moved the surface to where the returns are): see FitResponse.
  bool fit_offset = true;
};

// The response fitted on `surface` (e.g. the first level's mesh): the capture reduced to at most about
// 16 x 16 points (every k-th grid point), `time_downsample` bins summed, bins before the gate dropped
// (recon/diagnose/reduce_capture.h); `surface` rendered there once (PrepareForwardData); then FitEffects
// with the diagnosis' own effects: temporal_blur/gaussian (the jitter's width, started at SensorModel's
// default 60 ps FWHM), temporal_blur/tail_fraction (a share f of the response delayed by an exponential of
// tau), time_offset/global (carried as the IRF's offset) and background, started at `background`'s value.
// Returns the fitted model per native bin; the report says what was fitted, on what, and the deviances.
Result<SensorEstimate> FitResponse(const Capture& capture, const Mesh& surface,
                                   const SensorEstimate& background, const ResponseFitOptions& options);

}  // namespace umbra::recon::synthesis
