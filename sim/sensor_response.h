// Sensor response: the expected counts a detector records (DESIGN.md section 2):
//   lambda_b = gain_m * (I conv IRF)(t - time_offset_m) + background + dark counts,
//   then dead time / pile-up (Coates 1968, extended to a steady pulse train: a detection in bin b needs no
//   earlier detection within the dead time, in this pulse or an earlier one) with afterpulses (each
//   detection triggers one with probability p after an exponential delay tau, cascading, wrapping into later
//   laser periods, lost in a later detection's dead time as photons are), then Poisson. The inverse of the
//   pile-up (InvertStationaryDetection) lives here too, beside its forward model, for reconstruction's
//   correction.
// Counts are per scan point over SensorModel::exposure_s, i.e. over N = laser_repetition_rate_hz *
// exposure_s pulses; pile-up is computed per pulse from lambda_b / N.
// The photon-by-photon sampler of the same model is sim/photon_sampler.h.
#pragma once

#include <span>
#include <vector>

#include "core/capture.h"
#include "core/sensor_model.h"
#include "core/status.h"
#include "core/time_axis.h"

namespace umbra::sim {

struct SensorSimulationOptions {
  std::uint64_t seed = 0;
  bool convolve_irf = true;  // false when the input already holds the IRF (e.g. rendered with convolve_irf)
  bool poisson = true;       // false: write the expected counts (after every distortion) as histograms
  int threads = 0;           // 0 = all; results do not depend on it (one random stream per measurement)
  Status Validate() const;
};

struct SensorSimulationSummary {
  double seconds = 0.0;
  double expected_signal_counts = 0.0;      // after gain and IRF, before pile-up, all measurements
  double expected_background_counts = 0.0;  // background + dark counts
  double expected_afterpulse_counts = 0.0;
  double pile_up_loss = 0.0;  // fraction of expected counts lost to dead time
  double total_counts = 0.0;  // sampled (or expected when !poisson)
};

// Expected counts of one measurement (all effects, before Poisson) from its expected intensity (counts that
// a perfect detector would see, before gain). `out` has time.bins entries.
void ExpectedCounts(const SensorModel& model, const TimeAxis& time, int measurement,
                    std::span<const float> intensity, bool convolve_irf, std::span<double> out,
                    SensorSimulationSummary* summary = nullptr);

// Replaces capture->histograms (expected intensities, e.g. from RenderTransients scaled to photons) by
// sensor counts: raw_counts gets the Poisson counts and histograms = counts (or the expected counts, with
// raw_counts cleared, when !options.poisson). Sets capture->sensor_model = model.
Status SimulateSensor(const SensorModel& model, const SensorSimulationOptions& options, Capture* capture,
                      SensorSimulationSummary* summary = nullptr);

// Shifts a histogram later by `shift_bins` bins (fractional: split linearly between two bins).
void ShiftHistogram(std::span<double> histogram, double shift_bins);

// Convolves each histogram of `capture` with the IRF discretised on its bins (energy kept inside the axis
// is what falls inside it; the response's own offset is applied).
void ConvolveIrf(const Irf& irf, const TimeAxis& time, std::span<float> histograms);
// The same for one histogram in double.
void ConvolveIrf(const Irf& irf, const TimeAxis& time, std::span<double> histogram);

// Afterpulses of the detections `det` in the histogram window, folded into the laser period: each detection
// at t triggers one with probability p at t + dead + Exp(tau) (after the detector recovers), tau and dead in
// bins, the window starting at bin `window_start` of a period of `period_bins` bins. With `cascade` the
// afterpulses trigger their own (the expected afterpulses of primary detections); without, `det` already
// holds every detection (a measured histogram) and one generation is their expected afterpulses.
std::vector<double> Afterpulses(std::span<const double> det, double p, double tau_bins, int dead_bins,
                                int period_bins, int window_start, bool cascade = true);

// Detections per pulse over one whole laser period (bins 0..P-1, `photons_per_pulse` the photons per pulse
// arriving in each) of a non-paralysable detector with afterpulsing, as the photon sampler has it: every
// detection (afterpulses too) triggers an afterpulse with probability p at its recovery, `delay_bins` (the
// dead time) later, plus Exp(tau); photons and afterpulses are lost while an earlier detection (within
// `dead_bins`, counting the own bin as StationaryDetectionProbability does) holds the detector dead. An
// afterpulse firing s bins after its trigger's recovery is lost when anything arrived since that recovery
// (s < delay, the detector was alive then) or when the detector is dead at its bin (s >= delay). Solved by
// marching the expected values around the period until they repeat, jumping over the geometric tail of
// a slowly converging march (afterpulse delays of many periods). `total` includes `afterpulses`.
struct StationaryDetections {
  std::vector<double> total, afterpulses;
  long laps = 0;  // periods marched
};
struct StationaryMarch {
  bool extrapolate = true;  // false: march lap by lap only (the reference the tests compare against)
  // Converged when the change still to come is below tolerance * value + absolute_tolerance in every bin
  // (detections per pulse).
  double tolerance = 1e-11, absolute_tolerance = 1e-13;
  long max_laps = 5000;
};
StationaryDetections StationaryDetectionWithAfterpulses(std::span<const double> photons_per_pulse,
                                                        int dead_bins, int delay_bins, double p,
                                                        double tau_bins, const StationaryMarch& march = {});

// Coates (1968) pile-up: detection probabilities per pulse from the expected photons per pulse and bin, for
// a dead time of `dead_bins` bins (>= bins: at most one detection per pulse).
std::vector<double> CoatesDetectionProbability(std::span<const double> photons_per_pulse, int dead_bins);

// Detection probabilities per pulse in the window's bins for a steady pulse train of a non-paralysable
// detector: Coates where at most one detection fits in a pulse, but the detector may still be dead from
// earlier pulses (a dead time reaching into the next period, background and
// dark counts outside the window, `outside_per_bin` photons per pulse and bin there). The window starts at
// bin `window_start` of a period of `period_bins` bins. Used by ExpectedCounts.
std::vector<double> StationaryDetectionProbability(std::span<const double> photons_per_pulse,
                                                   int window_start, int period_bins, int dead_bins,
                                                   double outside_per_bin);

// The inverse of StationaryDetectionProbability: the expected photons per pulse in each window bin from the
// detections per pulse there (same window, period, dead time and outside photons). Bins whose detections
// fill all their live time (a saturated detector) get the rate of 1 - 1e-9 detection probability.
std::vector<double> InvertStationaryDetection(std::span<const double> detections_per_pulse, int window_start,
                                              int period_bins, int dead_bins, double outside_per_bin);

// Dead time / pile-up of one histogram of expected counts over the model's exposure (signal and background,
// before afterpulses; the background and dark counts of the model fill the period outside the window):
// replaces the photons by the detections (ApplyPileUp, used by ExpectedCounts) or the detections by the
// photons (InvertPileUp, reconstruction's correction). No dead time: unchanged.
void ApplyPileUp(const SensorModel& model, const TimeAxis& time, std::span<double> counts);
void InvertPileUp(const SensorModel& model, const TimeAxis& time, std::span<double> counts);

}  // namespace umbra::sim
