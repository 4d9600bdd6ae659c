// Estimating the instrument response function (timing jitter) from a measured IRF histogram, e.g. the
// direct return of a flat target or shared/data/irf/jitter.mat. Fits a Gaussian or an exponentially
// modified Gaussian (EMG: Gaussian jitter convolved with the exponential diffusion tail of a SPAD) plus a
// flat background by Poisson maximum likelihood (deviance residuals in Ceres), with parameter uncertainties
// from the covariance.
#pragma once

#include <span>
#include <string>

#include "core/sensor_model.h"
#include "core/status.h"

namespace umbra::calibration {

struct IrfFitOptions {
  IrfModel model = IrfModel::kEmg;  // kGaussian or kEmg
  bool fit_background = true;
  int max_iterations = 200;
  Status Validate() const;
};

struct IrfFitSummary {
  Irf irf;                  // the fitted response (offset_ps = Gaussian centre)
  Irf uncertainty;          // one standard deviation of sigma_ps, tau_ps and offset_ps
  double total_counts = 0;  // fitted number of counts under the response
  double background = 0;    // fitted flat background per input bin
  double reduced_chi2 = 0;  // Pearson chi^2 per degree of freedom (about 1 for a good Poisson fit)
  int iterations = 0;
  bool converged = false;
  std::string BriefReport() const;
};

// `times_ps[k]` is the centre of input bin k (a regular grid), `counts[k]` its count.
Result<IrfFitSummary> FitIrf(std::span<const double> times_ps, std::span<const double> counts,
                             const IrfFitOptions& options = {});

// Expected counts of bin k centred at t_ps with width step_ps for an EMG/Gaussian of total `counts`.
double IrfModelCounts(const Irf& irf, double t_ps, double step_ps, double total_counts, double background);

}  // namespace umbra::calibration
