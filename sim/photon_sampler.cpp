#include "sim/photon_sampler.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "core/units.h"
#include "sim/sensor_response.h"

namespace umbra::sim {

Status PhotonSamplerOptions::Validate() const {
  if (channel < 0) return InvalidArgumentError("photon sampler: channel must be >= 0");
  return Status::Ok();
}

namespace {

// Position on the photon process axis (below) in fixed point: pulse index << kFractionBits | position in
// the pulse. Integer adds keep the loop's dependency chain one cycle long; 2^-24 of a pulse is far finer
// than any gap matters, and 2^40 pulses (30 hours at 10 MHz) is far longer than one scan point.
constexpr int kFractionBits = 24;
constexpr std::uint64_t kNoMorePhotons = ~std::uint64_t{0};

// Photons form a Poisson process of rate 1 / mean_gap per pulse on the pulse axis: exponential gaps give
// Poisson counts per pulse and skip empty pulses without a draw each. `gap_scale` = mean gap * 2^24.
inline void AdvanceToNextPhoton(Rng& rng, double gap_scale, std::uint64_t& position) {
  const double gap = rng.StandardExponential() * gap_scale;
  if (gap >= 0x1.0p62) [[unlikely]] {
    position = kNoMorePhotons;
    return;
  }
  // Through int64: one instruction (a double -> uint64 conversion is a branchy sequence on x86-64).
  const auto step = static_cast<std::uint64_t>(static_cast<std::int64_t>(gap));
  position = position >= kNoMorePhotons - step ? kNoMorePhotons : position + step;
}

inline std::int64_t PulseOf(std::uint64_t position) {
  return static_cast<std::int64_t>(position >> kFractionBits);
}

}  // namespace

Result<PhotonSampler> PhotonSampler::Create(std::span<const double> expected_per_pulse, const TimeAxis& time,
                                            const SensorModel& model, int measurement,
                                            const PhotonSamplerOptions& options) {
  UMBRA_RETURN_IF_ERROR(options.Validate());
  UMBRA_RETURN_IF_ERROR(model.Validate());
  UMBRA_RETURN_IF_ERROR(time.Validate());
  if (expected_per_pulse.size() != static_cast<size_t>(time.bins))
    return InvalidArgumentError(
        fmt::format("photon sampler: {} expected values for {} bins", expected_per_pulse.size(), time.bins));
  PhotonSampler s;
  // Separate streams for photons and afterpulses: the events do not depend on how pulses are batched.
  s.rng_ = Rng(options.seed, 2 * static_cast<std::uint64_t>(measurement));
  s.after_rng_ = Rng(options.seed, 2 * static_cast<std::uint64_t>(measurement) + 1);
  s.channel_ = options.channel;
  s.period_ps_ = 1e12 / model.laser_repetition_rate_hz;
  s.dead_ps_ = model.dead_time_ns * 1e3;
  s.afterpulse_tau_ps_ = model.afterpulsing_tau_ns * 1e3;
  s.bin_start_ps_ = SecondsToPicoseconds(time.start_s);
  s.bin_width_ps_ = SecondsToPicoseconds(time.bin_width_s);
  if (s.bin_start_ps_ < 0.0 || s.bin_start_ps_ + time.bins * s.bin_width_ps_ > s.period_ps_ * (1 + 1e-9))
    return InvalidArgumentError("photon sampler: the histogram window must lie within one laser period");

  // Signal (with IRF, offset, gain) per pulse in the window's bins.
  std::vector<double> lambda(expected_per_pulse.begin(), expected_per_pulse.end());
  if (options.apply_irf) ConvolveIrf(model.irf, time, std::span<double>(lambda));
  ShiftHistogram(lambda, model.time_offset_ps_at(measurement) / s.bin_width_ps_);
  double total = 0.0;
  for (double& v : lambda) {
    v = std::max(0.0, v * model.gain_at(measurement));
    total += v;
  }
  // Dark counts and the ambient background (background_counts_per_bin of every bin of the period, not only
  // the window's) arrive all round the laser period: counts outside a window shorter than the period still
  // leave the detector dead inside it, as the stationary pile-up model (sensor_response.h) has them.
  const double pulses_per_exposure = model.laser_repetition_rate_hz * model.exposure_s;
  const double background_per_pulse =
      pulses_per_exposure > 0.0
          ? model.background_counts_per_bin / pulses_per_exposure * (s.period_ps_ / s.bin_width_ps_)
          : 0.0;
  const double dark = model.dark_count_rate_hz / model.laser_repetition_rate_hz + background_per_pulse;
  s.photons_per_pulse_ = total + dark;
  s.gap_scale_ = s.photons_per_pulse_ > 0.0 ? 0x1.0p24 / s.photons_per_pulse_ : 0.0;
  s.afterpulse_rate_ = -std::log1p(-model.afterpulsing_probability);

  // Walker's alias table (Vose's construction) over the bins and, as entry n, the dark counts.
  const int n = time.bins;
  const int columns = n + 1;
  std::vector<double> prob(columns, 1.0);
  s.alias_index_.resize(columns);
  for (int c = 0; c < columns; ++c) s.alias_index_[c] = c;
  if (s.photons_per_pulse_ > 0.0) {
    std::vector<double> scaled(columns);
    std::vector<int> small, large;
    for (int c = 0; c < columns; ++c) {
      scaled[c] = (c < n ? lambda[c] : dark) / s.photons_per_pulse_ * columns;
      (scaled[c] < 1.0 ? small : large).push_back(c);
    }
    while (!small.empty() && !large.empty()) {
      const int lo = small.back(), hi = large.back();
      small.pop_back();
      prob[lo] = scaled[lo];
      s.alias_index_[lo] = hi;
      scaled[hi] -= 1.0 - scaled[lo];
      if (scaled[hi] < 1.0) {
        large.pop_back();
        small.push_back(hi);
      }
    }
  }
  s.alias_threshold_.resize(columns);
  s.alias_scale_.resize(2 * static_cast<size_t>(columns));
  for (int c = 0; c < columns; ++c) {
    const long double t = static_cast<long double>(prob[c]) * 0x1.0p64L;
    s.alias_threshold_[c] = prob[c] >= 1.0 ? ~std::uint64_t{0} : static_cast<std::uint64_t>(t);
    const double accept = static_cast<double>(s.alias_threshold_[c]);
    s.alias_scale_[2 * c] = accept > 0.0 ? 0x1.0p11 / accept : 0.0;
    s.alias_scale_[2 * c + 1] = accept < 0x1.0p64 ? 0x1.0p11 / (0x1.0p64 - accept) : 0.0;
  }
  s.pulse_arrivals_.reserve(16);
  s.photon_position_ = kNoMorePhotons;
  if (s.photons_per_pulse_ > 0.0) {
    s.photon_position_ = 0;  // the process starts at the beginning of pulse 0
    AdvanceToNextPhoton(s.rng_, s.gap_scale_, s.photon_position_);
  }
  if (model.afterpulsing_probability > 0.0)
    s.until_afterpulse_ = static_cast<std::int64_t>(
        std::min(std::floor(s.after_rng_.StandardExponential() / s.afterpulse_rate_), 4e18));
  return s;
}

inline PhotonSampler::Arrival PhotonSampler::SampleArrival(Rng& rng) const {
  // One 64-bit draw: r * columns = column + fraction; the fraction (64 bits) decides the alias and, rescaled
  // to [0, 1) within the branch taken, gives the position inside the bin (or the period, for dark counts).
  const std::uint64_t r = rng();
  const auto columns = static_cast<std::uint64_t>(alias_index_.size());
  const unsigned __int128 product = static_cast<unsigned __int128>(r) * columns;
  const auto column = static_cast<std::uint32_t>(product >> 64);
  const auto fraction = static_cast<std::uint64_t>(product);
  const std::uint64_t threshold = alias_threshold_[column];
  // Branch-free: which side of the threshold the fraction falls is a coin toss for the processor.
  const bool accept = fraction < threshold;
  const std::uint32_t entry = accept ? column : alias_index_[column];
  const std::uint64_t within = accept ? fraction : fraction - threshold;
  double u = static_cast<double>(static_cast<std::int64_t>(within >> 11)) *
             alias_scale_[2 * column + (accept ? 0 : 1)];
  u = std::min(u, 0x1.fffffffffffffp-1);  // rounding of the 64-bit fraction to double
  const auto n = static_cast<std::uint32_t>(columns - 1);
  if (entry == n) return {u * period_ps_, true};
  return {bin_start_ps_ + (entry + u) * bin_width_ps_, false};
}

std::int64_t PhotonSampler::ScheduleAfterpulse(double dead_end_ps) {
  pending_after_.push_back(dead_end_ps + after_rng_.StandardExponential() * afterpulse_tau_ps_);
  std::push_heap(pending_after_.begin(), pending_after_.end(), std::greater<>());
  // Each detection triggers an afterpulse with probability p: the detections between triggers are
  // geometric, skipped with one exponential draw (P(skip >= g) = (1 - p)^g).
  return static_cast<std::int64_t>(
      std::min(std::floor(after_rng_.StandardExponential() / afterpulse_rate_), 4e18));
}

void PhotonSampler::Next(std::int64_t pulses, std::vector<PhotonEvent>* events) {
  const std::int64_t end = next_pulse_ + pulses;
  stats_.pulses += pulses;
  next_pulse_ = end;
  if (PulseOf(photon_position_) < end)
    events->reserve(events->size() + 64 +
                    static_cast<size_t>(std::min(1.0, 1.05 * photons_per_pulse_) *
                                        static_cast<double>(end - PulseOf(photon_position_))));
  // The loop works on local copies of the state: an event's store could alias the members, which the
  // compiler would then reload after every event.
  Rng rng = rng_;
  std::uint64_t position = photon_position_;
  double dead_until = dead_until_ps_;
  std::int64_t until_afterpulse = until_afterpulse_;
  const double period = period_ps_, dead = dead_ps_, gap_scale = gap_scale_;
  const int channel = channel_;
  std::int64_t detections = 0, signal = 0, dark = 0, afterpulses = 0, lost = 0;

  // Records a detection unless it falls in the dead time of the previous one; true when recorded.
  auto emit = [&](std::int64_t pulse, double time_ps, bool afterpulse) {
    const double absolute_ps = static_cast<double>(pulse) * period + time_ps;
    if (absolute_ps < dead_until) {
      ++lost;
      return false;
    }
    events->push_back(PhotonEvent{pulse, time_ps, channel, afterpulse});
    ++detections;
    dead_until = absolute_ps + dead;
    if (until_afterpulse >= 0 && until_afterpulse-- == 0) until_afterpulse = ScheduleAfterpulse(dead_until);
    return true;
  };
  auto flush_afterpulses = [&](double before_ps) {
    while (!pending_after_.empty() && pending_after_.front() < before_ps) {
      std::pop_heap(pending_after_.begin(), pending_after_.end(), std::greater<>());
      const double t = pending_after_.back();
      pending_after_.pop_back();
      const auto pulse = static_cast<std::int64_t>(std::floor(t / period));
      if (emit(pulse, t - static_cast<double>(pulse) * period, true)) ++afterpulses;
    }
  };
  auto detect = [&](std::int64_t pulse, const Arrival& a) {
    if (!pending_after_.empty()) flush_afterpulses(static_cast<double>(pulse) * period + a.time_ps);
    if (emit(pulse, a.time_ps, false)) ++(a.dark ? dark : signal);
  };

  while (PulseOf(position) < end) {
    const std::int64_t pulse = PulseOf(position);
    const Arrival first = SampleArrival(rng);
    AdvanceToNextPhoton(rng, gap_scale, position);
    if (PulseOf(position) != pulse) [[likely]] {  // one photon in this pulse: almost always
      detect(pulse, first);
      continue;
    }
    // All photons of this pulse, in time order.
    pulse_arrivals_.assign(1, first);
    do {
      pulse_arrivals_.push_back(SampleArrival(rng));
      AdvanceToNextPhoton(rng, gap_scale, position);
    } while (PulseOf(position) == pulse);
    const size_t k = pulse_arrivals_.size();
    for (size_t i = 1; i < k; ++i)
      for (size_t j = i; j > 0 && pulse_arrivals_[j].time_ps < pulse_arrivals_[j - 1].time_ps; --j)
        std::swap(pulse_arrivals_[j], pulse_arrivals_[j - 1]);
    for (const Arrival& a : pulse_arrivals_) detect(pulse, a);
  }
  flush_afterpulses(static_cast<double>(end) * period);

  rng_ = rng;
  photon_position_ = position;
  dead_until_ps_ = dead_until;
  until_afterpulse_ = until_afterpulse;
  stats_.detections += detections;
  stats_.signal += signal;
  stats_.dark += dark;
  stats_.afterpulses += afterpulses;
  stats_.lost_to_dead_time += lost;
}

Result<std::vector<double>> SampleHistogram(std::span<const double> expected_per_pulse, const TimeAxis& time,
                                            const SensorModel& model, std::int64_t pulses,
                                            const PhotonSamplerOptions& options) {
  UMBRA_ASSIGN_OR_RETURN(PhotonSampler sampler,
                         PhotonSampler::Create(expected_per_pulse, time, model, 0, options));
  std::vector<double> histogram(time.bins, 0.0);
  const double start_ps = SecondsToPicoseconds(time.start_s),
               width_ps = SecondsToPicoseconds(time.bin_width_s);
  std::vector<PhotonEvent> events;
  // In batches: memory stays bounded for long exposures.
  for (std::int64_t done = 0; done < pulses; done += 1'000'000) {
    events.clear();
    sampler.Next(std::min<std::int64_t>(1'000'000, pulses - done), &events);
    for (const PhotonEvent& e : events) {
      const double k = std::floor((e.time_ps - start_ps) / width_ps);
      if (k >= 0 && k < time.bins) histogram[static_cast<size_t>(k)] += 1.0;
    }
  }
  return histogram;
}

Result<std::vector<double>> SampleSteadyLightTimes(const SensorModel& model, double photon_rate_hz,
                                                   std::int64_t pulses, std::uint64_t seed) {
  // The whole period as the window, in bins of about 100 ps, evenly lit.
  const double period_ps = 1e12 / model.laser_repetition_rate_hz;
  TimeAxis time;
  time.bins = std::max(1, static_cast<int>(std::ceil(period_ps / 100.0)));
  time.bin_width_s = period_ps / time.bins * 1e-12;
  time.start_s = 0.0;
  SensorModel steady = model;
  steady.background_counts_per_bin = 0.0;
  steady.gain.clear();
  steady.time_offset_ps.clear();
  std::vector<double> per_pulse(time.bins, photon_rate_hz / model.laser_repetition_rate_hz / time.bins);
  PhotonSamplerOptions options;
  options.seed = seed;
  options.apply_irf = false;
  UMBRA_ASSIGN_OR_RETURN(PhotonSampler sampler, PhotonSampler::Create(per_pulse, time, steady, 0, options));
  std::vector<PhotonEvent> events;
  sampler.Next(pulses, &events);
  std::vector<double> times(events.size());
  for (size_t i = 0; i < events.size(); ++i)
    times[i] = static_cast<double>(events[i].pulse) * period_ps + events[i].time_ps;
  return times;
}

}  // namespace umbra::sim
