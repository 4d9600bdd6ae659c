#include "calibration/inter_arrival_fit.h"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "calibration/poisson_deviance.h"

namespace umbra::calibration {

double InterArrivalHistogram::total() const {
  double t = beyond;
  for (double c : counts) t += c;
  return t;
}

InterArrivalHistogram InterArrivalHistogram::FromTimes(std::span<const double> times_ps, double bin_width_ps,
                                                       int bins) {
  InterArrivalHistogram h;
  h.bin_width_ps = bin_width_ps;
  h.counts.assign(std::max(bins, 0), 0.0);
  for (size_t i = 1; i < times_ps.size(); ++i) {
    const double k = std::floor((times_ps[i] - times_ps[i - 1]) / bin_width_ps);
    if (k >= 0 && k < bins)
      h.counts[static_cast<size_t>(k)] += 1.0;
    else if (k >= bins)
      h.beyond += 1.0;
  }
  return h;
}

Status InterArrivalFitOptions::Validate() const {
  if (min_intervals < 10) return InvalidArgumentError("inter-arrival fit: min_intervals must be >= 10");
  if (!(max_reduced_chi2 > 0)) return InvalidArgumentError("inter-arrival fit: max_reduced_chi2 must be > 0");
  if (max_iterations <= 0) return InvalidArgumentError("inter-arrival fit: max_iterations must be positive");
  return Status::Ok();
}

namespace {

// P(gap - d > s) of the mixture (header): 1 before the dead time ends.
template <typename T>
T Survival(const T& s, const T& rate, const T& pending, const T& after_rate) {
  using std::exp;
  if (!(s > T(0))) return T(1.0);
  return (1.0 - pending) * exp(-rate * s) + pending * exp(-(rate + after_rate) * s);
}

// Expected count of the gaps in [lo, hi) ns (hi < 0: to infinity) among `total` gaps.
struct GapBin {
  double lo, hi, count, total;
  template <typename T>
  T Expected(const T* dead, const T* rate, const T* pending, const T* tau) const {
    const T after_rate = 1.0 / tau[0];
    const T upper = Survival(T(lo) - dead[0], rate[0], pending[0], after_rate);
    const T lower = hi < 0 ? T(0.0) : Survival(T(hi) - dead[0], rate[0], pending[0], after_rate);
    return total * (upper - lower);
  }
  template <typename T>
  bool operator()(const T* dead, const T* rate, const T* pending, const T* tau, T* residual) const {
    residual[0] = PoissonDevianceResidual(Expected(dead, rate, pending, tau), count);
    return true;
  }
};

}  // namespace

Result<InterArrivalFitSummary> FitInterArrival(const InterArrivalHistogram& histogram,
                                               const InterArrivalFitOptions& options,
                                               const std::string& source) {
  UMBRA_RETURN_IF_ERROR(options.Validate());
  const double w_ns = histogram.bin_width_ps * 1e-3;
  const int n = static_cast<int>(histogram.counts.size());
  if (!(w_ns > 0) || n < 16)
    return InvalidArgumentError(source + ": inter-arrival histogram needs >= 16 bins of positive width");
  const double total = histogram.total();
  if (total < options.min_intervals)
    return InvalidArgumentError(fmt::format(
        "{}: too few counts: {:.0f} inter-arrival intervals, the dead time / afterpulsing / dark-count fit "
        "needs at least {} (record longer under steady light)",
        source, total, options.min_intervals));
  int first = 0;
  while (first < n && histogram.counts[first] <= 0) ++first;
  if (first >= n - 8)
    return InvalidArgumentError(source +
                                ": the inter-arrival histogram is empty below its last bins (bins too "
                                "short for the gaps: use longer bins)");

  // Bins from the first occupied one: native near the cut-off (the afterpulse excess), then growing by 2 %.
  std::vector<GapBin> bins;
  std::vector<std::pair<int, int>> ranges;  // native bins of each fitted bin
  for (int k = first; k < n;) {
    const int size = std::max(1, static_cast<int>((k - first) * 0.02));
    const int end = std::min(n, k + size);
    double c = 0;
    for (int j = k; j < end; ++j) c += histogram.counts[j];
    bins.push_back({k * w_ns, end * w_ns, c, total});
    ranges.push_back({k, end});
    k = end;
  }
  bins.push_back({n * w_ns, -1.0, histogram.beyond, total});

  // Start: d in the middle of the first occupied bin, r from the mean gap beyond it, the afterpulse excess
  // from the first bins against the exponential extrapolated from the later ones.
  double dead = (first + 0.5) * w_ns;
  double mean_gap = 0;
  for (int k = first; k < n; ++k) mean_gap += histogram.counts[k] * ((k + 0.5) * w_ns - dead);
  mean_gap += histogram.beyond * (n * w_ns - dead);
  // The fraction of gaps past the window is the exponential's survival there when there are enough of them.
  double rate = histogram.beyond > 0.01 * total ? -std::log(histogram.beyond / total) / (n * w_ns - dead)
                                                : total / std::max(mean_gap, w_ns);
  double pending = 0.02, tau = std::max(5.0 * w_ns, 0.05 / rate);

  ceres::Problem problem;
  for (const GapBin& b : bins)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<GapBin, 1, 1, 1, 1, 1>(new GapBin(b)), nullptr,
                             &dead, &rate, &pending, &tau);
  problem.SetParameterLowerBound(&dead, 0, first * w_ns);
  problem.SetParameterUpperBound(&dead, 0, (first + 1) * w_ns);
  problem.SetParameterLowerBound(&rate, 0, 1e-12);
  problem.SetParameterLowerBound(&pending, 0, 0.0);
  problem.SetParameterUpperBound(&pending, 0, 0.95);
  problem.SetParameterLowerBound(&tau, 0, 0.2 * w_ns);
  ceres::Solver::Options solver_options;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.logging_type = ceres::SILENT;
  solver_options.function_tolerance = 1e-12;
  solver_options.parameter_tolerance = 1e-12;
  ceres::Solver::Summary solver_summary;
  ceres::Solve(solver_options, &problem, &solver_summary);

  InterArrivalFitSummary s;
  s.intervals = total;
  s.converged = solver_summary.termination_type == ceres::CONVERGENCE;
  double chi2 = 0;
  int used = 0;
  for (const GapBin& b : bins) {
    const double m = b.Expected(&dead, &rate, &pending, &tau);
    if (m > 0) {
      chi2 += (b.count - m) * (b.count - m) / m;
      ++used;
    }
  }
  s.reduced_chi2 = chi2 / std::max(1, used - 4);
  if (s.reduced_chi2 > options.max_reduced_chi2)
    return InvalidArgumentError(fmt::format(
        "{}: no steady light: the inter-arrival times do not follow a dead-time-limited Poisson process "
        "(reduced chi^2 {:.1f}); record under steady (unpulsed) light, or with the laser off for dark counts",
        source, s.reduced_chi2));

  // Afterpulses follow within a small part of the mean gap; an "afterpulse" delay comparable to it is a
  // second count rate (a source that changes, bunching), not afterpulsing.
  if (pending > 0.01 && rate * tau > 0.2)
    return InvalidArgumentError(fmt::format(
        "{}: no steady light: the gaps hold a second time scale of {:.4g} ns against a mean gap of {:.4g} ns "
        "(a changing or bunched source); record under steady (unpulsed) light, or with the laser off for "
        "dark "
        "counts",
        source, tau, 1.0 / rate));
  double var_dead = 0, var_rate = 0, var_pending = 0, var_tau = 0;
  ceres::Covariance::Options cov_options;
  cov_options.algorithm_type = ceres::DENSE_SVD;
  cov_options.null_space_rank = -1;
  ceres::Covariance covariance(cov_options);
  std::vector<std::pair<const double*, const double*>> blocks = {
      {&dead, &dead}, {&rate, &rate}, {&pending, &pending}, {&tau, &tau}};
  if (covariance.Compute(blocks, &problem)) {
    covariance.GetCovarianceBlock(&dead, &dead, &var_dead);
    covariance.GetCovarianceBlock(&rate, &rate, &var_rate);
    covariance.GetCovarianceBlock(&pending, &pending, &var_pending);
    covariance.GetCovarianceBlock(&tau, &tau, &var_tau);
  }
  const double scale = std::max(1.0, s.reduced_chi2);
  s.dead_time_ns = dead;
  s.dead_time_sigma_ns = std::sqrt(std::max(var_dead * scale, 0.0));
  s.rate_hz = rate * 1e9;
  s.rate_sigma_hz = std::sqrt(std::max(var_rate * scale, 0.0)) * 1e9;
  s.pending_fraction = pending;
  s.afterpulsing_tau_ns = tau;
  s.afterpulsing_tau_sigma_ns = std::sqrt(std::max(var_tau * scale, 0.0));
  // p from pi (header): p = pi (1 - c) / (1 - pi c).
  const double c = rate * tau / (1.0 + rate * tau) * std::exp(-dead / tau);
  s.afterpulsing_probability = pending * (1.0 - c) / (1.0 - pending * c);
  s.afterpulsing_sigma =
      std::sqrt(std::max(var_pending * scale, 0.0)) * (1.0 - c) / ((1.0 - pending * c) * (1.0 - pending * c));
  s.model_counts.assign(n, 0.0);
  for (size_t i = 0; i + 1 < bins.size(); ++i) {
    const auto [lo, hi] = ranges[i];
    for (int k = lo; k < hi; ++k) {
      const GapBin one{k * w_ns, (k + 1) * w_ns, 0.0, total};
      s.model_counts[k] = one.Expected(&dead, &rate, &pending, &tau);
    }
  }
  return s;
}

std::string InterArrivalFitSummary::BriefReport() const {
  return fmt::format(
      "inter-arrival fit of {:.0f} gaps: dead time {:.3f} +- {:.3f} ns, primary rate {:.5g} +- {:.2g} Hz, "
      "afterpulsing {:.4f} +- {:.4f} (tau {:.2f} +- {:.2f} ns), reduced chi2 {:.3g}{}",
      intervals, dead_time_ns, dead_time_sigma_ns, rate_hz, rate_sigma_hz, afterpulsing_probability,
      afterpulsing_sigma, afterpulsing_tau_ns, afterpulsing_tau_sigma_ns, reduced_chi2,
      converged ? "" : " (not converged)");
}

}  // namespace umbra::calibration
