// Maximum-likelihood fit of the forward model with a set of effects: the global scale (photons per unit
// transport; started from its closed form) and every effect's parameters, minimising the Poisson deviance
// with Ceres (Levenberg-Marquardt on the signed deviance residuals, numeric derivatives of the sensor
// response, parameter bounds from the effects).
#pragma once

#include <span>
#include <vector>

#include "core/status.h"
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
  double deviance = 0.0;
  int iterations = 0;
  bool converged = false;
};

// Fits `effects` on top of data.base. `initial` (per effect, may be empty or shorter) gives starting
// values; effects without one try their parameters' starts (one parameter after the other, the others at
// their best so far) and begin from the best by deviance.
Result<FitSummary> FitEffects(const ForwardData& data, std::span<const Effect* const> effects,
                              std::span<const std::vector<double>> initial, const FitOptions& options);

// Closed form of the scale for a model linear in it (no pile-up): sum(k - background) / sum(signal).
double ClosedFormScale(const ForwardData& data, const SensorModel& model);

}  // namespace umbra::recon::diagnose
