// Sensor model applied to expected histograms (DESIGN.md section 2):
//   lambda_b = gain_m * (I conv IRF)(t - time_offset_m) + background + dark counts,
//   plus afterpulses (each detection triggers one with probability p after an exponential delay tau,
//   cascading, wrapping into later laser periods), then dead time / pile-up (Coates 1968, extended to a
//   steady pulse train: a detection in bin b needs no earlier detection within the dead time, in this pulse
//   or an earlier one), then Poisson.
// Counts are per scan point over SensorModel::exposure_s, i.e. over N = laser_repetition_rate_hz *
// exposure_s pulses; pile-up is computed per pulse from lambda_b / N.
//
// PhotonSampler draws the individual detections (pulse index, time in the pulse, channel) of one scan point
// pulse by pulse, for the simulated time tagger: dead time carried across pulses, afterpulses, dark counts,
// jitter. Cheap per photon: photons are a Poisson process on the pulse axis, so one exponential gap per
// photon gives its pulse (empty pulses skipped, counts per pulse Poisson); one 64-bit draw gives its time
// from an alias table over the bins plus one dark-count entry; afterpulses are decided by a geometric skip
// over detections.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/capture.h"
#include "core/sensor_model.h"
#include "core/status.h"
#include "core/time_axis.h"
#include "sim/rng.h"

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

// Convolves each histogram of `capture` with the IRF discretised on its bins (energy kept inside the axis
// is what falls inside it; the response's own offset is applied).
void ConvolveIrf(const Irf& irf, const TimeAxis& time, std::span<float> histograms);
// The same for one histogram in double.
void ConvolveIrf(const Irf& irf, const TimeAxis& time, std::span<double> histogram);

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

// One detection event of the simulated time tagger.
struct PhotonEvent {
  std::int64_t pulse = 0;  // index of the laser pulse the event falls in
  double time_ps = 0.0;    // time since that pulse's sync, in [0, period)
  int channel = 1;
  bool afterpulse = false;  // for tests and statistics; a real tagger cannot tell
};

struct PhotonSamplerOptions {
  std::uint64_t seed = 0;
  int channel = 1;
  bool apply_irf = true;  // jitter from the model's IRF (false: the input already holds it)
  Status Validate() const;
};

struct PhotonSamplerStats {
  std::int64_t pulses = 0;
  std::int64_t detections = 0;  // events emitted
  std::int64_t signal = 0;      // of which signal + background photons (afterpulses: `afterpulses`)
  std::int64_t dark = 0;
  std::int64_t afterpulses = 0;
  std::int64_t lost_to_dead_time = 0;
};

// Detections of one scan point, pulse by pulse. `expected_per_pulse` holds the expected photons per pulse in
// each bin of `time` reaching the detector (before gain; the model's gain_at(measurement), IRF, background,
// dark counts, afterpulsing and dead time are applied here).
class PhotonSampler {
 public:
  static Result<PhotonSampler> Create(std::span<const double> expected_per_pulse, const TimeAxis& time,
                                      const SensorModel& model, int measurement,
                                      const PhotonSamplerOptions& options);

  // Appends the events of the next `pulses` laser pulses (in time order) to `events`.
  void Next(std::int64_t pulses, std::vector<PhotonEvent>* events);

  double period_ps() const { return period_ps_; }
  // Expected photons per pulse before dead time (signal + background + dark).
  double photons_per_pulse() const { return photons_per_pulse_; }
  const PhotonSamplerStats& stats() const { return stats_; }

 private:
  PhotonSampler() = default;
  struct Arrival {
    double time_ps;
    bool dark;
  };
  // Arrival time of one photon in its pulse, and whether it is a dark count.
  Arrival SampleArrival(Rng& rng) const;
  // Queues the afterpulse of a detection whose dead time ends at `dead_end_ps` (absolute); returns the
  // number of detections until the next one that triggers an afterpulse.
  std::int64_t ScheduleAfterpulse(double dead_end_ps);

  Rng rng_{0};
  Rng after_rng_{0};
  int channel_ = 1;
  double period_ps_ = 0.0;
  double dead_ps_ = 0.0;
  double afterpulse_tau_ps_ = 0.0;
  double afterpulse_rate_ = 0.0;  // -log(1 - afterpulsing probability): geometric skip over detections
  double photons_per_pulse_ = 0.0;
  double gap_scale_ = 0.0;  // mean gap between photons in pulses, times 2^24 (fixed-point process axis)
  // Alias table over the bins of the signal + background distribution and one last entry for dark counts
  // (uniform over the period); acceptance thresholds scaled to 2^64.
  std::vector<std::uint64_t> alias_threshold_;
  std::vector<std::uint32_t> alias_index_;
  std::vector<double> alias_scale_;  // per column: 2^11 / (2^64 P(accept)) and 2^11 / (2^64 P(alias))
  double bin_start_ps_ = 0.0;
  double bin_width_ps_ = 0.0;
  std::int64_t next_pulse_ = 0;
  std::uint64_t photon_position_ = 0;    // of the next photon (drawn ahead) on the process axis, fixed point
  std::int64_t until_afterpulse_ = -1;   // detections before the next one that triggers an afterpulse
  double dead_until_ps_ = -1e300;        // absolute time (pulse * period + t)
  std::vector<double> pending_after_;    // absolute times of pending afterpulses (min-heap)
  std::vector<Arrival> pulse_arrivals_;  // photons of the pulse being emitted
  PhotonSamplerStats stats_;
};

}  // namespace umbra::sim
