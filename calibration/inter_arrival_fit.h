// Dead time, afterpulsing and the primary (Poisson) count rate of a SPAD from the inter-arrival histogram
// of its detections under steady light (a T2 stream: ambient or CW light, or the laser off for dark
// counts). The model is the photon sampler's detector (sim/photon_sampler.h): non-paralysable dead time d,
// primary arrivals Poisson at rate r, each detection triggering an afterpulse with probability p at the end
// of the dead time plus an exponential delay tau (Straka et al., JLT 2020, for the counting statistics of an
// actively quenched SPAD). After a recovery the next detection is the first of the next primary arrival and
// a pending afterpulse, so for s = gap - d >= 0 the gap density is the mixture
//   g(s) = (1 - pi) r e^{-r s} + pi (r + 1/tau) e^{-(r + 1/tau) s},
// pi the probability that an afterpulse is pending at the recovery: the fresh one (p) or one that a primary
// photon pre-empted and that outlived its dead time (memoryless, so it is again Exp(tau) from the recovery):
//   pi = p + (1 - p) pi c,  c = r tau / (1 + r tau) e^{-d / tau}.
// The afterpulse excess over the Poisson exponential is the pi component. Fitted by Poisson likelihood on the
// bin-integrated mixture (deviance residuals in Ceres), d inside the first occupied bin; uncertainties from
// the covariance.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "core/status.h"

namespace umbra::calibration {

// Gaps between consecutive detections of one channel: bin k covers [k w, (k+1) w); `beyond` counts the
// gaps past the last bin.
struct InterArrivalHistogram {
  double bin_width_ps = 0.0;
  std::vector<double> counts;
  double beyond = 0.0;
  double total() const;
  // From absolute detection times (ps, increasing) of one channel.
  static InterArrivalHistogram FromTimes(std::span<const double> times_ps, double bin_width_ps, int bins);
};

struct InterArrivalFitOptions {
  int min_intervals = 2000;  // fewer: too few counts for a fit
  // Largest reduced chi^2 accepted: above it the gaps do not follow steady-light statistics (a pulsed
  // source, a drifting rate).
  double max_reduced_chi2 = 3.0;
  int max_iterations = 200;
  Status Validate() const;
};

struct InterArrivalFitSummary {
  double dead_time_ns = 0.0, dead_time_sigma_ns = 0.0;
  double rate_hz = 0.0, rate_sigma_hz = 0.0;  // primary arrivals (light + dark counts), before dead time
  double afterpulsing_probability = 0.0, afterpulsing_sigma = 0.0;  // per detection
  double afterpulsing_tau_ns = 0.0, afterpulsing_tau_sigma_ns = 0.0;
  double pending_fraction = 0.0;  // pi of the mixture
  double intervals = 0.0;
  double reduced_chi2 = 0.0;
  bool converged = false;
  // The fitted model's expected count in each input bin (for plots).
  std::vector<double> model_counts;
  std::string BriefReport() const;
};

// `source` names the recording in error messages.
Result<InterArrivalFitSummary> FitInterArrival(const InterArrivalHistogram& histogram,
                                               const InterArrivalFitOptions& options,
                                               const std::string& source);

}  // namespace umbra::calibration
