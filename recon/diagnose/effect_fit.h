// Maximum-likelihood fit of the forward model with a set of effects: the global scale (photons per unit
// transport; started from its closed form) and every effect's parameters, minimising the Poisson deviance
// with Ceres (Levenberg-Marquardt on the signed deviance residuals, numeric derivatives of the sensor
// response, parameter bounds from the effects). Transport effects re-render the scene for every parameter
// vector the fit evaluates (finite differences over their few parameters; one render per vector, cached).
// The albedo nuisance's coefficients (albedo.h) are fitted alongside: its log gain adds to the log scale
// of each point, so their derivatives are the log scale's times the polynomial terms (no extra evaluation).
#pragma once

#include <span>
#include <vector>

#include "core/status.h"
#include "recon/diagnose/albedo.h"
#include "recon/diagnose/effect.h"
#include "recon/diagnose/forward_model.h"

namespace umbra::recon::diagnose {

struct FitOptions {
  int max_iterations = 40;
  int threads = 0;  // 0 = all
  Status Validate() const;
};

struct FitSummary {
  double scale = 0.0;
  std::vector<std::vector<double>> params;  // per effect
  std::vector<double> albedo;  // the albedo nuisance's coefficients (albedo.h; none without terms)
  double deviance = 0.0;
  int iterations = 0;
  bool converged = false;
};

// Fits `effects` on top of data.base. `initial` (per effect, may be empty or shorter) gives starting
// values; effects without one try their parameters' starts (one parameter after the other, the others at
// their best so far) and begin from the best by deviance. `held` (per effect, may be empty): effects whose
// parameters stay at their `initial` values (a transport effect held so that the trial of another one on
// top of it renders once). `albedo`: the nuisance fitted alongside, from `albedo_start` (zeros where
// empty).
Result<FitSummary> FitEffects(const ForwardData& data, std::span<const Effect* const> effects,
                              std::span<const std::vector<double>> initial, const FitOptions& options,
                              const std::vector<bool>& held = {}, const AlbedoNuisance& albedo = {},
                              std::span<const double> albedo_start = {});

// The model the fitted expected counts come from: data.base changed by `effects` at `fit`'s parameters,
// with the albedo nuisance's gain.
SensorModel FittedModel(const ForwardData& data, std::span<const Effect* const> effects,
                        const FitSummary& fit, const AlbedoNuisance& albedo);

// The transport with `effects`' scene changes (effect.h: changes_transport) re-rendered; data.transport
// when none changes it.
Result<std::vector<double>> TransportWith(const ForwardData& data, std::span<const Effect* const> effects,
                                          std::span<const std::vector<double>> params);

// Closed form of the scale for a model linear in it (no pile-up): sum(k - background) / sum(signal).
double ClosedFormScale(const ForwardData& data, const SensorModel& model);

}  // namespace umbra::recon::diagnose
