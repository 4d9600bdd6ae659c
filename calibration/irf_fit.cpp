#include "calibration/irf_fit.h"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "calibration/poisson_deviance.h"
#include "core/irf_cdf.h"
#include "core/median.h"

namespace umbra::calibration {

namespace {

// Expected count of one bin [t - step/2, t + step/2): the response integrated over it, on a background.
template <typename T>
T BinCounts(double t, double step, IrfModel model, const T& amplitude, const T& mu, const T& sigma,
            const T& tau, const T& tau2, const T& w, const T& background) {
  auto cdf = [&](double x) {
    if (model == IrfModel::kEmg2) return IrfCdf2(T(x), sigma, tau, tau2, w, mu);
    return IrfCdf(T(x), sigma, tau, mu, model == IrfModel::kEmg);
  };
  return amplitude * (cdf(t + 0.5 * step) - cdf(t - 0.5 * step)) + background;
}

struct BinResidual {
  double t, count, step;
  IrfModel model;
  template <typename T>
  bool operator()(const T* const amplitude, const T* const mu, const T* const sigma, const T* const tau,
                  const T* const tau2, const T* const w, const T* const background, T* residual) const {
    residual[0] = PoissonDevianceResidual(
        BinCounts(t, step, model, amplitude[0], mu[0], sigma[0], tau[0], tau2[0], w[0], background[0]),
        count);
    return true;
  }
};

// The median count: the flat background level of a histogram whose response covers less than half of it.
double FloorLevel(std::span<const double> counts) { return std::max(0.0, Median(counts)); }

Result<IrfFitSummary> FitTable(std::span<const double> times_ps, std::span<const double> counts, double step,
                               const IrfFitOptions& options) {
  IrfFitSummary s;
  s.background = options.fit_background ? FloorLevel(counts) : 0.0;
  s.irf.model = IrfModel::kTable;
  s.irf.table_step_ps = step;
  s.irf.table_start_ps = times_ps.front() - 0.5 * step;
  s.irf.table.resize(counts.size());
  for (size_t k = 0; k < counts.size(); ++k) {
    s.irf.table[k] = std::max(0.0, counts[k] - s.background);
    s.total_counts += s.irf.table[k];
  }
  for (double& v : s.irf.table) v /= s.total_counts;
  s.fwhm_ps = s.irf.fwhm_ps();
  // The FWHM is read off the counts (Irf::fwhm_ps interpolates the half-maximum crossings): its uncertainty
  // from their Poisson noise by the delta method, var = sum_k (dFWHM / dc_k)^2 c_k, the derivatives by
  // central differences of the same fwhm_ps (only the bins at the crossings and the peak, which sets the
  // half level, have any). The table is the binned response: its FWHM differs from a continuous shape's by
  // up to about half a bin, a resolution, not a noise that a longer recording would shrink.
  double variance = 0.0;
  for (size_t k = 0; k < counts.size(); ++k) {
    if (!(counts[k] > 0.0) || !(s.irf.table[k] > 0.0)) continue;
    const double h = 0.1 * std::sqrt(counts[k]) / s.total_counts;  // in the normalised table
    Irf up = s.irf, down = s.irf;
    up.table[k] += h;
    down.table[k] = std::max(0.0, down.table[k] - h);
    const double derivative =
        (up.fwhm_ps() - down.fwhm_ps()) / ((up.table[k] - down.table[k]) * s.total_counts);
    variance += derivative * derivative * counts[k];
  }
  s.fwhm_sigma_ps = std::sqrt(variance);
  s.model_counts.resize(counts.size());
  for (size_t k = 0; k < counts.size(); ++k)
    s.model_counts[k] = s.irf.table[k] * s.total_counts + s.background;
  s.converged = true;
  return s;
}

}  // namespace

Status IrfFitOptions::Validate() const {
  if (fix_shape && shape.model == IrfModel::kTable)
    return InvalidArgumentError("irf fit: a fixed shape needs a gaussian or emg model");
  if (fix_shape) UMBRA_RETURN_IF_ERROR(shape.Validate());
  if (min_counts < 1) return InvalidArgumentError("irf fit: min_counts must be >= 1");
  if (max_iterations <= 0) return InvalidArgumentError("irf fit: max_iterations must be positive");
  return Status::Ok();
}

double IrfModelCounts(const Irf& irf, double t_ps, double step_ps, double total_counts, double background) {
  const IrfModel model = irf.model == IrfModel::kEmg && !(irf.tau_ps > 0) ? IrfModel::kGaussian : irf.model;
  return BinCounts(t_ps, step_ps, model, total_counts, irf.offset_ps, std::max(irf.sigma_ps, 1e-9),
                   irf.tau_ps, irf.tau2_ps, irf.tail2_fraction, background);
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
  const double floor_level = FloorLevel(counts);
  const size_t peak = std::max_element(counts.begin(), counts.end()) - counts.begin();
  double total = 0, mean = 0;
  for (size_t k = 0; k < counts.size(); ++k) {
    const double c = std::max(0.0, counts[k] - floor_level);
    total += c;
    mean += c * times_ps[k];
  }
  if (!(total >= options.min_counts))
    return InvalidArgumentError(fmt::format(
        "too few counts: {:.0f} above the background, an IRF fit needs at least {} (record the direct "
        "return longer)",
        total, options.min_counts));
  const size_t peak_bin = std::max_element(counts.begin(), counts.end()) - counts.begin();
  if (peak_bin < 2 || peak_bin + 2 >= counts.size())
    return InvalidArgumentError(fmt::format(
        "the response is cut off: its peak is in bin {} of {}; an IRF fit needs the rising edge and the tail "
        "(a recording whose time axis starts before the return)",
        peak_bin, counts.size()));
  if (!options.fix_shape && options.model == IrfModel::kTable)
    return FitTable(times_ps, counts, step, options);
  mean /= total;
  const double half = 0.5 * (counts[peak] - floor_level) + floor_level;
  size_t lo = peak, hi = peak;
  while (lo > 0 && counts[lo] > half) --lo;
  while (hi + 1 < counts.size() && counts[hi] > half) ++hi;
  const double fwhm = std::max((hi - lo) * step, step);

  IrfModel model = options.fix_shape ? options.shape.model : options.model;
  if (model == IrfModel::kEmg && options.fix_shape && !(options.shape.tau_ps > 0))
    model = IrfModel::kGaussian;
  const bool emg = model != IrfModel::kGaussian;
  double amplitude = total, mu = times_ps[peak], sigma = fwhm / 2.3548, tau = std::max(mean - mu, step);
  double tau2 = 4.0 * tau, w = 0.0;
  if (emg) sigma *= 0.7;
  if (options.fix_shape) {
    sigma = std::max(options.shape.sigma_ps, 1e-9);
    tau = emg ? std::max(options.shape.tau_ps, 0.05 * step) : step;
    sigma = std::max(sigma, 0.05 * step);
    tau2 = std::max(options.shape.tau2_ps, step);  // within its bound even where unused
    w = options.shape.tail2_fraction;
    mu = times_ps[peak] - (emg ? 0.5 * tau : 0.0);
  } else if (model == IrfModel::kEmg2) {
    // From the one-tail fit: a fast and a slow tail around its tail.
    IrfFitOptions one = options;
    one.model = IrfModel::kEmg;
    UMBRA_ASSIGN_OR_RETURN(const IrfFitSummary first, FitIrf(times_ps, counts, one));
    amplitude = first.total_counts;
    mu = first.irf.offset_ps;
    sigma = first.irf.sigma_ps;
    tau = 0.6 * first.irf.tau_ps;
    tau2 = 4.0 * first.irf.tau_ps;
    w = 0.2;
  }
  double background = floor_level;

  ceres::Problem problem;
  for (size_t k = 0; k < counts.size(); ++k) {
    auto* cost = new ceres::AutoDiffCostFunction<BinResidual, 1, 1, 1, 1, 1, 1, 1, 1>(
        new BinResidual{times_ps[k], counts[k], step, model});
    problem.AddResidualBlock(cost, nullptr, &amplitude, &mu, &sigma, &tau, &tau2, &w, &background);
  }
  problem.SetParameterLowerBound(&amplitude, 0, 0.0);
  problem.SetParameterLowerBound(&sigma, 0, 0.05 * step);
  problem.SetParameterLowerBound(&tau, 0, 0.05 * step);
  problem.SetParameterLowerBound(&tau2, 0, 0.05 * step);
  problem.SetParameterLowerBound(&w, 0, 0.0);
  problem.SetParameterUpperBound(&w, 0, 1.0);
  problem.SetParameterLowerBound(&background, 0, 0.0);
  // The shape parameters this fit frees.
  std::vector<double*> shape;
  if (!options.fix_shape) {
    shape.push_back(&sigma);
    if (emg) shape.push_back(&tau);
    if (model == IrfModel::kEmg2) shape.push_back(&tau2), shape.push_back(&w);
  }
  for (double* p : {&sigma, &tau, &tau2, &w})
    if (std::find(shape.begin(), shape.end(), p) == shape.end()) problem.SetParameterBlockConstant(p);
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
  // Unknown (NaN, null in JSON) unless the covariance is computed below.
  const double unknown = std::numeric_limits<double>::quiet_NaN();
  summary.uncertainty.sigma_ps = summary.uncertainty.tau_ps = summary.uncertainty.offset_ps = unknown;
  summary.uncertainty.tau2_ps = summary.uncertainty.tail2_fraction = unknown;
  summary.fwhm_sigma_ps = unknown;
  summary.irf.model = model;
  summary.irf.sigma_ps = sigma;
  summary.irf.tau_ps = emg ? tau : 0.0;
  if (model == IrfModel::kEmg2) summary.irf.tau2_ps = tau2, summary.irf.tail2_fraction = w;
  summary.irf.offset_ps = mu;
  summary.total_counts = amplitude;
  summary.background = background;
  summary.iterations = static_cast<int>(solver_summary.iterations.size());
  summary.converged = solver_summary.termination_type == ceres::CONVERGENCE;
  double chi2 = 0;
  summary.model_counts.resize(counts.size());
  for (size_t k = 0; k < counts.size(); ++k) {
    const double m = BinCounts(times_ps[k], step, model, amplitude, mu, sigma, tau, tau2, w, background);
    summary.model_counts[k] = m;
    if (m > 0) chi2 += (counts[k] - m) * (counts[k] - m) / m;
  }
  const int free_params = 2 + static_cast<int>(shape.size()) + (options.fit_background ? 1 : 0);
  summary.reduced_chi2 = chi2 / std::max<int>(1, counts.size() - free_params);
  summary.fwhm_ps = summary.irf.fwhm_ps();

  ceres::Covariance::Options cov_options;
  ceres::Covariance covariance(cov_options);
  std::vector<const double*> blocks = {&mu};
  blocks.insert(blocks.end(), shape.begin(), shape.end());
  std::vector<std::pair<const double*, const double*>> pairs;
  for (size_t i = 0; i < blocks.size(); ++i)
    for (size_t j = i; j < blocks.size(); ++j) pairs.push_back({blocks[i], blocks[j]});
  if (covariance.Compute(pairs, &problem)) {
    // Scale by the reduced chi^2 so the uncertainty reflects the actual scatter (over-dispersion).
    const double scale = std::max(1.0, summary.reduced_chi2);
    auto cov = [&](const double* a, const double* b) {
      double v = 0;
      covariance.GetCovarianceBlock(a, b, &v);
      return v * scale;
    };
    auto sd = [&](const double* p) { return std::sqrt(std::max(0.0, cov(p, p))); };
    summary.uncertainty.offset_ps = sd(&mu);
    if (!options.fix_shape) {
      summary.uncertainty.sigma_ps = sd(&sigma);
      summary.uncertainty.tau_ps = emg ? sd(&tau) : 0.0;
      summary.uncertainty.tau2_ps = model == IrfModel::kEmg2 ? sd(&tau2) : 0.0;
      summary.uncertainty.tail2_fraction = model == IrfModel::kEmg2 ? sd(&w) : 0.0;
      // FWHM(shape) to first order: its gradient by central differences.
      std::vector<double> gradient;
      for (double* p : shape) {
        const double saved = *p, h = 0.01 * std::max(std::abs(saved), p == &w ? 0.01 : step);
        auto fwhm_at = [&](double v) {
          *p = v;
          Irf i = summary.irf;
          i.sigma_ps = sigma, i.tau_ps = tau, i.tau2_ps = tau2, i.tail2_fraction = w;
          return i.fwhm_ps();
        };
        gradient.push_back((fwhm_at(saved + h) - fwhm_at(saved - h)) / (2 * h));
        *p = saved;
      }
      double var = 0;
      for (size_t i = 0; i < shape.size(); ++i)
        for (size_t j = 0; j < shape.size(); ++j) var += gradient[i] * gradient[j] * cov(shape[i], shape[j]);
      summary.fwhm_sigma_ps = std::sqrt(std::max(0.0, var));
    }
  }
  return summary;
}

std::string IrfFitSummary::BriefReport() const {
  if (irf.model == IrfModel::kTable)
    return fmt::format(
        "irf table of {} samples at {:.3g} ps: FWHM {:.2f} +- {:.2f} ps, background {:.3g}/bin",
        irf.table.size(), irf.table_step_ps, fwhm_ps, fwhm_sigma_ps, background);
  return fmt::format(
      "irf fit ({}): sigma {:.2f} +- {:.2f} ps, tau {:.2f} +- {:.2f} ps, offset {:.2f} +- {:.2f} ps, "
      "{}FWHM {:.2f} +- {:.2f} ps, background {:.3g}/bin, reduced chi2 {:.3g}, {} iterations{}",
      IrfModelName(irf.model), irf.sigma_ps, uncertainty.sigma_ps, irf.tau_ps, uncertainty.tau_ps,
      irf.offset_ps, uncertainty.offset_ps,
      irf.model == IrfModel::kEmg2
          ? fmt::format("slow tail {:.2f} +- {:.2f} ps holding {:.3f} +- {:.3f}, ", irf.tau2_ps,
                        uncertainty.tau2_ps, irf.tail2_fraction, uncertainty.tail2_fraction)
          : "",
      fwhm_ps, fwhm_sigma_ps, background, reduced_chi2, iterations, converged ? "" : " (not converged)");
}

}  // namespace umbra::calibration
