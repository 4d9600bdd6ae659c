#include "calibration/irf_fit.h"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace umbra::calibration {

namespace {

constexpr double kSqrt2 = 1.4142135623730951;
constexpr double kSqrtPi = 1.7724538509055159;

// EMG probability density (Grushka 1972): f(x) = 1/(2 tau) exp(s^2/(2 tau^2) - x/tau) erfc((s/tau -
// x/s)/sqrt2), x = t - mu. For large erfc arguments the product is evaluated with erfc's asymptote to avoid
// inf * 0.
template <typename T>
T EmgPdf(const T& x, const T& sigma, const T& tau) {
  using std::erfc;
  using std::exp;
  const T z = (sigma / tau - x / sigma) / kSqrt2;
  const T exponent = sigma * sigma / (2.0 * tau * tau) - x / tau;
  if (z > T(5.0)) return exp(exponent - z * z) / (z * kSqrtPi) / (2.0 * tau);
  return exp(exponent) * erfc(z) / (2.0 * tau);
}

template <typename T>
T GaussPdf(const T& x, const T& sigma) {
  using std::exp;
  return exp(-0.5 * x * x / (sigma * sigma)) / (sigma * kSqrt2 * kSqrtPi);
}

// Poisson deviance residual of one bin: sign(m - c) sqrt(2 (m - c + c log(c / m))). Least squares on these
// is the Poisson maximum-likelihood fit, unbiased at low counts (unlike chi^2 weighted by the data).
struct BinResidual {
  double t, count, step;
  bool emg;
  template <typename T>
  bool operator()(const T* const amplitude, const T* const mu, const T* const sigma, const T* const tau,
                  const T* const background, T* residual) const {
    using std::log;
    using std::sqrt;
    const T x = T(t) - mu[0];
    const T pdf = emg ? EmgPdf(x, sigma[0], tau[0]) : GaussPdf(x, sigma[0]);
    const T m = amplitude[0] * pdf * step + background[0] + 1e-12;
    const T diff = m - count;
    const T deviance = count > 0 ? T(2.0) * (diff + count * log(count / m)) : T(2.0) * m;
    // Near m = c the deviance is ~(m - c)^2 / c; use that form where the square root is ill-conditioned.
    if (deviance < T(1e-10)) {
      residual[0] = diff / sqrt(std::max(count, 1.0));
    } else {
      residual[0] = diff < T(0.0) ? -sqrt(deviance) : sqrt(deviance);
    }
    return true;
  }
};

}  // namespace

Status IrfFitOptions::Validate() const {
  if (model == IrfModel::kTable) return InvalidArgumentError("irf fit: model must be gaussian or emg");
  if (max_iterations <= 0) return InvalidArgumentError("irf fit: max_iterations must be positive");
  return Status::Ok();
}

double IrfModelCounts(const Irf& irf, double t_ps, double step_ps, double total_counts, double background) {
  const double x = t_ps - irf.offset_ps;
  const double pdf = (irf.model == IrfModel::kEmg && irf.tau_ps > 0) ? EmgPdf(x, irf.sigma_ps, irf.tau_ps)
                                                                     : GaussPdf(x, irf.sigma_ps);
  return total_counts * pdf * step_ps + background;
}

Result<IrfFitSummary> FitIrf(std::span<const double> times_ps, std::span<const double> counts,
                             const IrfFitOptions& options) {
  UMBRA_RETURN_IF_ERROR(options.Validate());
  if (times_ps.size() != counts.size() || times_ps.size() < 8)
    return InvalidArgumentError(fmt::format("irf fit: need >= 8 matching times and counts, got {} and {}",
                                            times_ps.size(), counts.size()));
  const double step = (times_ps.back() - times_ps.front()) / (times_ps.size() - 1);
  if (!(step > 0)) return InvalidArgumentError("irf fit: times must increase");

  // Initial guess from the moments of the histogram above its median (background) level.
  std::vector<double> sorted(counts.begin(), counts.end());
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double floor_level = std::max(0.0, sorted[sorted.size() / 2]);
  const size_t peak = std::max_element(counts.begin(), counts.end()) - counts.begin();
  double total = 0, mean = 0;
  for (size_t k = 0; k < counts.size(); ++k) {
    const double c = std::max(0.0, counts[k] - floor_level);
    total += c;
    mean += c * times_ps[k];
  }
  if (!(total > 0))
    return InvalidArgumentError("irf fit: the histogram holds no counts above its background");
  mean /= total;
  const double half = 0.5 * (counts[peak] - floor_level) + floor_level;
  size_t lo = peak, hi = peak;
  while (lo > 0 && counts[lo] > half) --lo;
  while (hi + 1 < counts.size() && counts[hi] > half) ++hi;
  const double fwhm = std::max((hi - lo) * step, step);

  const bool emg = options.model == IrfModel::kEmg;
  double amplitude = total, mu = times_ps[peak], sigma = fwhm / 2.3548, tau = std::max(mean - mu, step);
  if (emg) sigma *= 0.7;
  double background = floor_level;

  ceres::Problem problem;
  for (size_t k = 0; k < counts.size(); ++k) {
    auto* cost = new ceres::AutoDiffCostFunction<BinResidual, 1, 1, 1, 1, 1, 1>(
        new BinResidual{times_ps[k], counts[k], step, emg});
    problem.AddResidualBlock(cost, nullptr, &amplitude, &mu, &sigma, &tau, &background);
  }
  problem.SetParameterLowerBound(&amplitude, 0, 0.0);
  problem.SetParameterLowerBound(&sigma, 0, 0.05 * step);
  problem.SetParameterLowerBound(&tau, 0, 0.05 * step);
  problem.SetParameterLowerBound(&background, 0, 0.0);
  if (!emg) problem.SetParameterBlockConstant(&tau);
  if (!options.fit_background) {
    background = 0;
    problem.SetParameterBlockConstant(&background);
  }

  ceres::Solver::Options solver_options;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary solver_summary;
  ceres::Solve(solver_options, &problem, &solver_summary);

  IrfFitSummary summary;
  summary.irf.model = options.model;
  summary.irf.sigma_ps = sigma;
  summary.irf.tau_ps = emg ? tau : 0.0;
  summary.irf.offset_ps = mu;
  summary.total_counts = amplitude;
  summary.background = background;
  summary.iterations = static_cast<int>(solver_summary.iterations.size());
  summary.converged = solver_summary.termination_type == ceres::CONVERGENCE;
  const int free_params = 3 + (emg ? 1 : 0) + (options.fit_background ? 1 : 0);
  summary.reduced_chi2 = 2.0 * solver_summary.final_cost / std::max<int>(1, counts.size() - free_params);

  ceres::Covariance::Options cov_options;
  ceres::Covariance covariance(cov_options);
  std::vector<std::pair<const double*, const double*>> blocks = {{&mu, &mu}, {&sigma, &sigma}};
  if (emg) blocks.push_back({&tau, &tau});
  if (covariance.Compute(blocks, &problem)) {
    // Scale by the reduced chi^2 so the uncertainty reflects the actual scatter (over-dispersion).
    const double scale = std::max(1.0, summary.reduced_chi2);
    double v = 0;
    covariance.GetCovarianceBlock(&mu, &mu, &v);
    summary.uncertainty.offset_ps = std::sqrt(v * scale);
    covariance.GetCovarianceBlock(&sigma, &sigma, &v);
    summary.uncertainty.sigma_ps = std::sqrt(v * scale);
    if (emg) {
      covariance.GetCovarianceBlock(&tau, &tau, &v);
      summary.uncertainty.tau_ps = std::sqrt(v * scale);
    } else {
      summary.uncertainty.tau_ps = 0;
    }
  }
  return summary;
}

std::string IrfFitSummary::BriefReport() const {
  return fmt::format(
      "irf fit ({}): sigma {:.2f} +- {:.2f} ps, tau {:.2f} +- {:.2f} ps, offset {:.2f} +- {:.2f} ps, "
      "FWHM {:.2f} ps, background {:.3g}/bin, reduced chi2 {:.3g}, {} iterations{}",
      IrfModelName(irf.model), irf.sigma_ps, uncertainty.sigma_ps, irf.tau_ps, uncertainty.tau_ps,
      irf.offset_ps, uncertainty.offset_ps, irf.fwhm_ps(), background, reduced_chi2, iterations,
      converged ? "" : " (not converged)");
}

}  // namespace umbra::calibration
