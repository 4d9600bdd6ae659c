// Afterpulsing from the tail after a strong peak in a T3 histogram (microtimes over the whole laser period):
// every detection triggers an afterpulse with probability p at the end of its dead time plus Exp(tau), so
// away from the peak the expected counts are
//   mu_b = (1 - D_b) (B + p (K_tau * d)_b),
// d the measured histogram itself (every detection, afterpulses included, so one generation of the kernel is
// exact), K_tau the delayed exponential of the simulator's afterpulse model (sim::Afterpulses, folded over
// the period), B the flat background, and D_b the probability that the detector is still dead at bin b from
// a detection within the dead time before it: the measured detections per pulse summed over that dead time
// (non-paralysable: at most one detection fits in it). Without D_b the arrivals lost behind the strong
// peak's dead time would bias p and tau by about 5 % at 5 % detections per pulse. Poisson likelihood over the
// bins outside the peak: B and p by Newton steps (the log-likelihood is concave in them), tau by a search of
// the profile likelihood; uncertainties from the Fisher information (the tau derivative by a central
// difference of the same model).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "core/status.h"

namespace umbra::calibration {

struct AfterpulseTailFitOptions {
  double dead_time_ns = 0.0;      // from `--kind deadtime` (afterpulses start a dead time after the peak)
  double period_ps = 0.0;         // the laser period the histogram covers
  double pulses = 0.0;            // laser pulses (syncs) the histogram was recorded over
  double min_peak_counts = 1e4;   // fewer in the peak: too few afterpulses to see
  double max_sigma = 0.005;       // a p less certain than this (absolute) is refused as not measurable
  double max_reduced_chi2 = 3.0;  // above: the tail is not background + afterpulses (a decay, a drift)
  Status Validate() const;
};

struct AfterpulseTailFitSummary {
  double probability = 0.0, probability_sigma = 0.0;
  double tau_ns = 0.0, tau_sigma_ns = 0.0;
  double background_per_bin = 0.0, background_sigma = 0.0;
  double peak_counts = 0.0;
  int fitted_bins = 0;
  double reduced_chi2 = 0.0;
  std::vector<double> model_counts;  // mu_b in every bin (the peak's bins: the measured counts)
  std::string BriefReport() const;
};

// `counts[b]`: detections in microtime bin b of width `bin_width_ps`, the bins covering the whole period.
// `source` names the recording in errors.
Result<AfterpulseTailFitSummary> FitAfterpulseTail(std::span<const double> counts, double bin_width_ps,
                                                   const AfterpulseTailFitOptions& options,
                                                   const std::string& source);

}  // namespace umbra::calibration
