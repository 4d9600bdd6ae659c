// Estimating the instrument response function (timing jitter) from a measured IRF histogram, e.g. the
// direct return of a flat target, a white spot's PTU, or shared/data/irf/jitter.mat. Parametric: a Gaussian
// or an exponentially modified Gaussian (EMG: Gaussian jitter convolved with the exponential diffusion tail,
// or a sum of two EMGs for a fast and a slow tail) plus a flat background, fitted by Poisson maximum
// likelihood (deviance residuals in Ceres) to the response integrated over each bin with core's IrfCdf (the
// same integral as Irf::Discretise, which the simulator convolves with); uncertainties from the covariance.
// Non-parametric: the background-subtracted histogram as an Irf table.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "core/sensor_model.h"
#include "core/status.h"

namespace umbra::calibration {

struct IrfFitOptions {
  IrfModel model = IrfModel::kEmg;  // kGaussian, kEmg, kEmg2 (two tails) or kTable
  bool fit_background = true;
  // Fit only the offset, the counts and the background, with the shape (sigma_ps, tau_ps) of `shape`: the
  // time zero of one scan point's direct return.
  bool fix_shape = false;
  Irf shape;
  int min_counts = 100;  // fewer counts above the background: too few for a fit
  int max_iterations = 200;
  Status Validate() const;
};

struct IrfFitSummary {
  Irf irf;          // the fitted response (offset_ps = Gaussian centre; kTable: the table)
  Irf uncertainty;  // one standard deviation of sigma_ps, tau_ps and offset_ps
  double fwhm_ps = 0, fwhm_sigma_ps = 0;
  double total_counts = 0;  // fitted number of counts under the response
  double background = 0;    // fitted flat background per input bin
  double reduced_chi2 = 0;  // Pearson chi^2 per degree of freedom (about 1 for a good Poisson fit)
  int iterations = 0;
  bool converged = false;
  std::vector<double> model_counts;  // the fitted expected count of each input bin (for plots)
  std::string BriefReport() const;
};

// `times_ps[k]` is the centre of input bin k (a regular grid), `counts[k]` its count.
Result<IrfFitSummary> FitIrf(std::span<const double> times_ps, std::span<const double> counts,
                             const IrfFitOptions& options = {});

// Expected counts of the bin centred at t_ps with width step_ps for a Gaussian/EMG response holding
// `total_counts`, on a flat background.
double IrfModelCounts(const Irf& irf, double t_ps, double step_ps, double total_counts, double background);

}  // namespace umbra::calibration
