// PhotonSampler draws the individual detections (pulse index, time in the pulse, channel) of one scan point
// pulse by pulse, for the simulated time tagger, from the sensor model of sim/sensor_response.h: dead time
// carried across pulses, afterpulses, dark counts, jitter. Cheap per photon: photons are a Poisson process
// on the pulse axis, so one exponential gap per photon gives its pulse (empty pulses skipped, counts per
// pulse Poisson); one 64-bit draw gives its time from an alias table over the bins plus one dark-count
// entry; afterpulses are decided by a geometric skip over detections.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/sensor_model.h"
#include "core/status.h"
#include "core/time_axis.h"
#include "sim/rng.h"

namespace umbra::sim {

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
  std::int64_t signal = 0;      // of which signal photons (afterpulses: `afterpulses`)
  std::int64_t dark = 0;        // of which dark counts and ambient background (all round the period)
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

// The histogram over `time`'s bins of the detections of `pulses` laser pulses (what a T3 histogrammer makes
// of the simulated tagger's stream; detections outside the window are not counted).
Result<std::vector<double>> SampleHistogram(std::span<const double> expected_per_pulse, const TimeAxis& time,
                                            const SensorModel& model, std::int64_t pulses,
                                            const PhotonSamplerOptions& options);

// The detection times (ps since the first pulse, in order) of one channel under steady light of
// `photon_rate_hz` primary photons (spread evenly over the laser period; the model's dark counts come on
// top) for `pulses` laser periods: what a T2 recording of a calibration under ambient or CW light holds
// (photon_rate_hz = 0: laser off, dark counts only).
Result<std::vector<double>> SampleSteadyLightTimes(const SensorModel& model, double photon_rate_hz,
                                                   std::int64_t pulses, std::uint64_t seed);

}  // namespace umbra::sim
