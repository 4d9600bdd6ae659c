#include "calibration/afterpulse_tail_fit.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/median.h"
#include "core/sensor_model.h"
#include "core/time_axis.h"
#include "core/units.h"
#include "sim/sensor_response.h"

namespace umbra::calibration {

namespace {

struct TailProblem {
  std::span<const double> counts;
  std::vector<int> bins;  // the fitted bins (outside the peak)
  int dead_bins = 0;
  int period_bins = 0;
  std::vector<double> live;  // 1 - D_b

  // (1 - D_b) (K_tau * d)_b in every bin.
  std::vector<double> Kernel(double tau_bins) const {
    std::vector<double> k =
        sim::Afterpulses(counts, 1.0, tau_bins, dead_bins, period_bins, 0, /*cascade=*/false);
    for (size_t b = 0; b < k.size(); ++b) k[b] *= live[b];
    return k;
  }
};

struct LinearFit {
  double background = 0.0, probability = 0.0, log_likelihood = -INFINITY;
};

double LogLikelihood(const TailProblem& t, const std::vector<double>& a, double background, double p) {
  double l = 0.0;
  for (int b : t.bins) {
    const double mu = background * t.live[b] + p * a[b];
    l += (t.counts[b] > 0 ? t.counts[b] * std::log(mu) : 0.0) - mu;
  }
  return l;
}

// The Poisson maximum likelihood of (B, p) >= 0 for a fixed kernel: Newton steps, halved while the
// (concave) log-likelihood does not increase.
LinearFit FitLinear(const TailProblem& t, const std::vector<double>& a) {
  double mean = 0.0;
  for (int b : t.bins) mean += t.counts[b] / t.bins.size();
  LinearFit f{std::max(mean, 1e-6), 0.0, 0.0};
  f.log_likelihood = LogLikelihood(t, a, f.background, f.probability);
  for (int iteration = 0; iteration < 100; ++iteration) {
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    Eigen::Matrix2d h = Eigen::Matrix2d::Zero();
    for (int b : t.bins) {
      const double mu = f.background * t.live[b] + f.probability * a[b];
      const Eigen::Vector2d d(t.live[b], a[b]);
      g += (t.counts[b] / mu - 1.0) * d;
      h += (std::max(t.counts[b], 0.5) / (mu * mu)) * d * d.transpose();
    }
    const Eigen::Vector2d step = h.ldlt().solve(g);
    bool improved = false;
    for (double scale = 1.0; scale > 1e-6; scale *= 0.5) {
      const double background = std::max(1e-9, f.background + scale * step[0]);
      const double p = std::max(0.0, f.probability + scale * step[1]);
      const double l = LogLikelihood(t, a, background, p);
      if (l > f.log_likelihood) {
        improved = l - f.log_likelihood > 1e-10 * std::abs(l);
        f = {background, p, l};
        break;
      }
    }
    if (!improved) break;
  }
  return f;
}

// The simulator's detector (sim::ExpectedCounts: stationary pile-up with cascading afterpulses, an
// afterpulse lost in a later detection's dead time as photons are) over the whole period, for theta = (B, p,
// tau in bins): B photons per bin everywhere (background and dark counts), plus the peak's photons, held at
// those its measured detections imply (their pile-up inverted; the afterpulses among them are a few 1e-4 of
// the peak).
struct SharedModel {
  SensorModel model;
  TimeAxis time;
  std::vector<double> peak_photons;  // per bin over the recording, 0 outside the peak

  SharedModel(std::span<const double> counts, const std::vector<bool>& in_peak, double bin_width_ps,
              double dead_time_ns, double pulses) {
    const int n = static_cast<int>(counts.size());
    time = TimeAxis{n, PicosecondsToSeconds(bin_width_ps), 0.0, false};
    model = SensorModel::Ideal();
    model.dead_time_ns = dead_time_ns;
    model.laser_repetition_rate_hz = 1e12 / (n * bin_width_ps);  // the histogram is the period
    model.exposure_s = pulses / model.laser_repetition_rate_hz;
    peak_photons.assign(counts.begin(), counts.end());
    sim::InvertPileUp(model, time, peak_photons);
    for (int b = 0; b < n; ++b)
      if (!in_peak[b]) peak_photons[b] = 0.0;
  }

  std::vector<double> Expected(const Eigen::Vector3d& theta) const {
    SensorModel m = model;
    m.background_counts_per_bin = theta[0];
    m.afterpulsing_probability = theta[1];
    m.afterpulsing_tau_ns = theta[2] * SecondsToPicoseconds(time.bin_width_s) * 1e-3;
    std::vector<float> signal(peak_photons.size());
    for (size_t b = 0; b < signal.size(); ++b)
      signal[b] = static_cast<float>(std::max(0.0, peak_photons[b] - theta[0]));
    std::vector<double> mu(signal.size());
    sim::ExpectedCounts(m, time, 0, signal, /*convolve_irf=*/false, mu);
    return mu;
  }
};

// Maximum likelihood of theta under the shared model on the fitted bins, by Fisher scoring from `start`
// (the reduced model's fit, close to it), the Jacobian by central differences (one-sided at a bound).
// Returns theta and its covariance (the inverse Fisher information); `mu` gets the expected counts.
struct SharedFit {
  Eigen::Vector3d theta;
  Eigen::Matrix3d covariance;
  std::vector<double> mu;
};

SharedFit FitShared(const TailProblem& t, const SharedModel& shared, const Eigen::Vector3d& start) {
  const Eigen::Vector3d lower(1e-9, 0.0, 0.5);
  auto log_likelihood = [&](const std::vector<double>& mu) {
    double l = 0.0;
    for (int b : t.bins) l += (t.counts[b] > 0 ? t.counts[b] * std::log(mu[b]) : 0.0) - mu[b];
    return l;
  };
  SharedFit f{start, Eigen::Matrix3d::Zero(), shared.Expected(start)};
  double l = log_likelihood(f.mu);
  for (int iteration = 0; iteration < 20; ++iteration) {
    std::vector<Eigen::Vector3d> jacobian(t.counts.size(), Eigen::Vector3d::Zero());
    for (int i = 0; i < 3; ++i) {
      const double h = 1e-4 * std::max(std::abs(f.theta[i]), i == 1 ? 0.01 : 1.0);
      Eigen::Vector3d up = f.theta, down = f.theta;
      up[i] += h;
      down[i] = std::max(lower[i], f.theta[i] - h);
      const std::vector<double> mu_up = shared.Expected(up), mu_down = shared.Expected(down);
      for (int b : t.bins) jacobian[b][i] = (mu_up[b] - mu_down[b]) / (up[i] - down[i]);
    }
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
    for (int b : t.bins) {
      g += (t.counts[b] / f.mu[b] - 1.0) * jacobian[b];
      info += jacobian[b] * jacobian[b].transpose() / f.mu[b];
    }
    f.covariance = info.inverse();
    const Eigen::Vector3d step = info.ldlt().solve(g);
    bool small = true;
    for (int i = 0; i < 3; ++i) small = small && std::abs(step[i]) < 1e-3 * std::sqrt(f.covariance(i, i));
    if (small) break;
    bool improved = false;
    for (double scale = 1.0; scale > 1e-3 && !improved; scale *= 0.5) {
      const Eigen::Vector3d theta = (f.theta + scale * step).cwiseMax(lower);
      std::vector<double> mu = shared.Expected(theta);
      const double next = log_likelihood(mu);
      if (next > l) f.theta = theta, f.mu = std::move(mu), l = next, improved = true;
    }
    if (!improved) break;
  }
  return f;
}

}  // namespace

Status AfterpulseTailFitOptions::Validate() const {
  if (!(dead_time_ns > 0))
    return InvalidArgumentError(
        "afterpulsing from a T3 tail needs the dead time (calibrate --kind deadtime into the same cal.json "
        "first): the afterpulses start a dead time after the peak");
  if (!(period_ps > 0) || !(pulses > 0))
    return InvalidArgumentError(
        "afterpulse tail fit: the laser period and the number of pulses must be positive");
  if (!(min_peak_counts > 0) || !(max_sigma > 0))
    return InvalidArgumentError("afterpulse tail fit: min_peak_counts and max_sigma must be positive");
  return Status::Ok();
}

std::string AfterpulseTailFitSummary::BriefReport() const {
  return fmt::format(
      "afterpulsing probability {:.5f} +- {:.5f}, tau {:.2f} +- {:.2f} ns, background {:.3f} +- {:.3f} "
      "counts "
      "per bin; {:.0f} counts in the peak, {} bins fitted, reduced chi^2 {:.2f}",
      probability, probability_sigma, tau_ns, tau_sigma_ns, background_per_bin, background_sigma, peak_counts,
      fitted_bins, reduced_chi2);
}

Result<AfterpulseTailFitSummary> FitAfterpulseTail(std::span<const double> counts, double bin_width_ps,
                                                   const AfterpulseTailFitOptions& options,
                                                   const std::string& source) {
  UMBRA_RETURN_IF_ERROR(options.Validate());
  const int n = static_cast<int>(counts.size());
  if (!(bin_width_ps > 0) || n < 16)
    return InvalidArgumentError(source +
                                ": the microtime histogram needs at least 16 bins of positive width");
  // The tail wraps into the next period: the histogram must cover all of it.
  if (std::abs(n * bin_width_ps - options.period_ps) > std::max(bin_width_ps, 0.01 * options.period_ps))
    return InvalidArgumentError(
        fmt::format("{}: the microtime histogram covers {:.2f} ns of the {:.2f} ns laser period; "
                    "afterpulsing from the tail "
                    "needs a T3 recording whose histogram spans the whole period",
                    source, n * bin_width_ps * 1e-3, options.period_ps * 1e-3));
  // The peak and its width above the median; its bins (5 FWHM before to 10 after) are left out.
  const int peak = static_cast<int>(std::max_element(counts.begin(), counts.end()) - counts.begin());
  const double floor = Median(counts);
  const double half = 0.5 * (counts[peak] + floor);
  int lo = peak, hi = peak;
  while (lo - peak > -n / 2 && counts[(lo - 1 + n) % n] > half) --lo;
  while (hi - peak < n / 2 && counts[(hi + 1) % n] > half) ++hi;
  const int fwhm = hi - lo + 1;
  std::vector<bool> in_peak(n, false);
  double peak_counts = 0.0;
  for (int k = -5 * fwhm; k <= 10 * fwhm; ++k) {
    const int b = ((peak + k) % n + n) % n;
    if (!in_peak[b]) peak_counts += std::max(0.0, counts[b] - floor);
    in_peak[b] = true;
  }
  if (peak_counts < options.min_peak_counts)
    return InvalidArgumentError(fmt::format(
        "{}: the strongest peak holds {:.0f} counts above the floor; afterpulsing from the tail needs a "
        "T3 recording of a strong peak (at least {:.0f} counts)",
        source, peak_counts, options.min_peak_counts));
  TailProblem t;
  t.counts = counts;
  t.period_bins = n;
  t.dead_bins = static_cast<int>(std::llround(options.dead_time_ns * 1e3 / bin_width_ps));
  std::vector<bool> recovery(n, false);
  for (int k = lo - 1; k <= hi + 1; ++k) recovery[((k + t.dead_bins) % n + n) % n] = true;
  for (int b = 0; b < n; ++b)
    if (!in_peak[b] && !recovery[b]) t.bins.push_back(b);
  // D_b: the detections per pulse in the dead time before bin b (wrapped over the period), the bin a whole
  // dead time back counting half (its detections' dead time ends inside bin b).
  t.live.assign(n, 1.0);
  {
    double window = 0.0;  // detections in bins (b - dead_bins, b)
    for (int k = 1; k < std::min(t.dead_bins, n); ++k) window += counts[((-k) % n + n) % n];
    for (int b = 0; b < n; ++b) {
      const double edge = 0.5 * counts[((b - t.dead_bins) % n + n) % n];
      t.live[b] = std::max(0.0, 1.0 - (window + edge) / options.pulses);
      window += counts[b];
      if (t.dead_bins > 1 && t.dead_bins <= n) window -= counts[((b + 1 - t.dead_bins) % n + n) % n];
    }
  }
  if (static_cast<int>(t.bins.size()) < 16)
    return InvalidArgumentError(source + ": the peak fills the period; no tail is left to fit");

  // tau: the profile likelihood on a log grid from 2 bins to 5 periods, then golden-section refinement.
  auto profile = [&](double log_tau) { return FitLinear(t, t.Kernel(std::exp(log_tau))).log_likelihood; };
  const double log_lo = std::log(2.0), log_hi = std::log(5.0 * n);
  constexpr int kGrid = 48;
  int best = 0;
  std::vector<double> grid(kGrid);
  for (int k = 0; k < kGrid; ++k) {
    grid[k] = profile(log_lo + (log_hi - log_lo) * k / (kGrid - 1));
    if (grid[k] > grid[best]) best = k;
  }
  const double step = (log_hi - log_lo) / (kGrid - 1);
  double a = log_lo + step * std::max(0, best - 1), c = log_lo + step * std::min(kGrid - 1, best + 1);
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = c - golden * (c - a), x2 = a + golden * (c - a), f1 = profile(x1), f2 = profile(x2);
  while (c - a > 1e-6) {
    if (f1 > f2) {
      c = x2, x2 = x1, f2 = f1, x1 = c - golden * (c - a), f1 = profile(x1);
    } else {
      a = x1, x1 = x2, f1 = f2, x2 = a + golden * (c - a), f2 = profile(x2);
    }
  }
  const double start_tau_bins = std::exp(0.5 * (a + c));
  const LinearFit start = FitLinear(t, t.Kernel(start_tau_bins));

  // The estimate: the shared model's likelihood from there.
  const SharedModel shared(counts, in_peak, bin_width_ps, options.dead_time_ns, options.pulses);
  const SharedFit fit =
      FitShared(t, shared, Eigen::Vector3d(start.background, start.probability, start_tau_bins));
  AfterpulseTailFitSummary s;
  s.model_counts.assign(counts.begin(), counts.end());
  double deviance = 0.0;
  for (int b : t.bins) {
    const double mu = fit.mu[b], y = counts[b];
    s.model_counts[b] = mu;
    deviance += 2.0 * ((y > 0 ? y * std::log(y / mu) : 0.0) - (y - mu));
  }
  const Eigen::Matrix3d& cov = fit.covariance;
  const double tau_bins = fit.theta[2];
  s.background_per_bin = fit.theta[0];
  s.background_sigma = std::sqrt(std::max(0.0, cov(0, 0)));
  s.probability = fit.theta[1];
  s.probability_sigma = std::sqrt(std::max(0.0, cov(1, 1)));
  s.tau_ns = tau_bins * bin_width_ps * 1e-3;
  s.tau_sigma_ns = std::sqrt(std::max(0.0, cov(2, 2))) * bin_width_ps * 1e-3;
  s.peak_counts = peak_counts;
  s.fitted_bins = static_cast<int>(t.bins.size());
  s.reduced_chi2 = deviance / std::max(1, s.fitted_bins - 3);
  if (!(s.reduced_chi2 <= options.max_reduced_chi2))
    return InvalidArgumentError(fmt::format(
        "{}: the counts after the peak are not a flat background plus afterpulses (reduced chi^2 {:.2f} > "
        "{:.2f}: a decay of the sample, a changing source?); afterpulsing from the tail needs a T3 recording "
        "of a direct reflection (a strong, short peak) ({})",
        source, s.reduced_chi2, options.max_reduced_chi2, s.BriefReport()));
  if (!(s.probability_sigma <= options.max_sigma))
    return InvalidArgumentError(fmt::format(
        "{}: the tail after the peak determines the afterpulsing probability only to +- {:.4f} (more than "
        "{:.4f}); a stronger peak or less background is needed ({})",
        source, s.probability_sigma, options.max_sigma, s.BriefReport()));
  return s;
}

}  // namespace umbra::calibration
