#include "sim/sensor_simulation.h"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <queue>
#include <random>

#include "core/units.h"
#include "sim/irf_kernel.h"

namespace umbra::sim {

Status SensorSimulationOptions::Validate() const {
  if (threads < 0) return InvalidArgumentError("sensor simulation: threads must be >= 0");
  return Status::Ok();
}

Status PhotonSamplerOptions::Validate() const {
  if (channel < 0) return InvalidArgumentError("photon sampler: channel must be >= 0");
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------------------------
// Expected counts.

namespace {

int ThreadCount(int requested) { return requested > 0 ? requested : omp_get_max_threads(); }

// Shifts a histogram later by `shift` bins (fractional: split linearly between two bins).
void ShiftHistogram(std::span<double> h, double shift) {
  if (shift == 0.0) return;
  const int n = static_cast<int>(h.size());
  const double fl = std::floor(shift);
  const int whole = static_cast<int>(fl);
  const double frac = shift - fl;
  std::vector<double> out(n, 0.0);
  for (int b = 0; b < n; ++b) {
    const int t0 = b + whole, t1 = t0 + 1;
    if (t0 >= 0 && t0 < n) out[t0] += (1.0 - frac) * h[b];
    if (t1 >= 0 && t1 < n) out[t1] += frac * h[b];
  }
  std::copy(out.begin(), out.end(), h.begin());
}

// Afterpulses (with cascades) of the detections `det` in the histogram window, folded into the laser period:
// each detection at t triggers one with probability p at t + dead + Exp(tau) (after the detector recovers).
// The window starts at bin `window_start` of a period of `period_bins` bins.
std::vector<double> Afterpulses(std::span<const double> det, double p, double tau_bins, int dead_bins,
                                int period_bins, int window_start) {
  const int n = static_cast<int>(det.size());
  std::vector<double> total(n, 0.0);
  if (p <= 0.0 || period_bins <= 0) return total;
  const double a = std::exp(-1.0 / std::max(tau_bins, 1e-12));
  const double a_period = std::pow(a, period_bins);
  auto wrap = [period_bins](long j) {
    return static_cast<int>(((j % period_bins) + period_bins) % period_bins);
  };
  std::vector<double> source(period_bins, 0.0), response(period_bins);
  for (int b = 0; b < n; ++b) source[wrap(window_start + b)] += det[b];
  double det_sum = 0.0;
  for (double v : det) det_sum += v;
  for (int generation = 0; generation < 64; ++generation) {
    // response = p * K (circularly) applied to source, K the exponential kernel delayed by dead_bins:
    // y[j] = a y[j-1] + (1 - a) x[j - dead], periodic steady state.
    auto pass = [&](double y0) {
      double y = y0;
      for (int j = 0; j < period_bins; ++j) {
        y = a * y + (1.0 - a) * source[wrap(static_cast<long>(j) - dead_bins)];
        response[j] = y;
      }
      return y;
    };
    const double end = pass(0.0);
    pass(a_period < 1.0 ? end / (1.0 - a_period) : end);
    double generated = 0.0;
    for (int j = 0; j < period_bins; ++j) {
      response[j] *= p;
      generated += response[j];
    }
    for (int b = 0; b < n; ++b) total[b] += response[wrap(window_start + b)];
    if (!(generated > 1e-12 * det_sum)) break;
    source.swap(response);
  }
  return total;
}

}  // namespace

std::vector<double> CoatesDetectionProbability(std::span<const double> lambda, int dead_bins) {
  // Coates (1968): P(detect in b) = (1 - exp(-lambda_b)) * P(no detection within the dead time before b);
  // with a dead time covering the window this is exp(-sum_{j<b} lambda_j) (1 - exp(-lambda_b)).
  const int n = static_cast<int>(lambda.size());
  std::vector<double> prob(n);
  double window = 0.0;
  for (int b = 0; b < n; ++b) {
    prob[b] = -std::expm1(-lambda[b]) * std::exp(-window);
    window += lambda[b];
    if (b - dead_bins + 1 >= 0 && dead_bins < n) window -= lambda[b - dead_bins + 1];
  }
  return prob;
}

std::vector<double> StationaryDetectionProbability(std::span<const double> photons_per_pulse,
                                                   int window_start, int period_bins, int dead_bins,
                                                   double outside_per_bin) {
  // On the periodic axis of one laser period (bins 0..period_bins-1, the window at window_start): a
  // non-paralysable detector is dead at bin b iff it detected within the dead time before b, and those
  // detections exclude each other, so with q the stationary detection probability per bin and pulse
  //   q_b = (1 - exp(-lambda_b)) (1 - sum_{j = b - dead_bins + 1}^{b - 1} q_j)   (indices mod period_bins;
  // dead_bins counts b itself, whose first photon is the one detected, as in CoatesDetectionProbability).
  // With a detector alive at the pulse's start and a dead time covering the rest of the window (at most one
  // detection per pulse) this is Coates (1968); a shorter dead time allows several detections per pulse,
  // where Coates' exp(-sum lambda) is the paralysable detector's and this the non-paralysable one's (the
  // photon sampler's). Detections of earlier pulses (dead time reaching over the period boundary, background
  // and dark counts outside the window) count too. Solved by sweeping around the period until it repeats.
  const int n = static_cast<int>(photons_per_pulse.size());
  const int p = std::max(period_bins, n + std::max(window_start, 0));
  std::vector<double> arrive(p, -std::expm1(-outside_per_bin));
  for (int b = 0; b < n; ++b) arrive[window_start + b] = -std::expm1(-photons_per_pulse[b]);
  std::vector<double> q(p, 0.0);
  // The bins before b that a detection keeps dead: whole periods (each sums to the period total) + a rest.
  const int before = std::max(dead_bins - 1, 0);
  const int whole = before / p, rest = before % p;
  for (int sweep = 0; sweep < 200; ++sweep) {
    double total = 0.0;
    for (double v : q) total += v;
    double partial = 0.0;  // q over the `rest` bins before b (cyclic), from the current values
    for (int j = p - rest; j < p; ++j) partial += q[j];
    double change = 0.0;
    for (int b = 0; b < p; ++b) {
      const double dead = std::min(1.0, whole * total + partial);
      const double next = arrive[b] * (1.0 - dead);
      change = std::max(change, std::abs(next - q[b]));
      total += next - q[b];
      q[b] = next;
      partial += q[b] - q[(b - rest + p) % p];  // the window moves on by one bin
    }
    if (change < 1e-13) break;
  }
  return std::vector<double>(q.begin() + window_start, q.begin() + window_start + n);
}

void ExpectedCounts(const SensorModel& model, const TimeAxis& time, int measurement,
                    std::span<const float> intensity, bool convolve_irf, std::span<double> out,
                    SensorSimulationSummary* summary) {
  const int n = time.bins;
  const double bw_ps = SecondsToPicoseconds(time.bin_width_s);
  std::vector<double> x(intensity.begin(), intensity.end());
  if (convolve_irf) ConvolveIrf(model.irf, time, std::span<double>(x));
  ShiftHistogram(x, model.time_offset_ps_at(measurement) / bw_ps);
  const double gain = model.gain_at(measurement);
  const double background = model.background_counts_per_bin + model.DarkCountsPerBin(time.bin_width_s);
  double signal_sum = 0.0;
  for (int b = 0; b < n; ++b) {
    x[b] *= gain;
    signal_sum += x[b];
    x[b] += background;
  }
  double lambda_sum = signal_sum + background * n;
  // Dead time and pile-up per pulse.
  const double pulses = model.laser_repetition_rate_hz * model.exposure_s;
  // The window's place in the laser period, in bins: pile-up and afterpulses fold over the period.
  const double period_ps = 1e12 / model.laser_repetition_rate_hz;
  const int period_bins = std::max(n, static_cast<int>(std::llround(period_ps / bw_ps)));
  const int window_start = static_cast<int>(std::llround(SecondsToPicoseconds(time.start_s) / bw_ps));
  std::vector<double> det = x;
  if (model.dead_time_ns > 0.0 && pulses > 0.0) {
    const int dead_bins = static_cast<int>(std::ceil(model.dead_time_ns * 1e3 / bw_ps));
    std::vector<double> per_pulse(n);
    for (int b = 0; b < n; ++b) per_pulse[b] = x[b] / pulses;
    // Outside the window the detector sees the background and dark counts only.
    const std::vector<double> prob =
        StationaryDetectionProbability(per_pulse, window_start, period_bins, dead_bins, background / pulses);
    for (int b = 0; b < n; ++b) det[b] = prob[b] * pulses;
  }
  double det_sum = 0.0;
  for (double v : det) det_sum += v;
  double after_sum = 0.0;
  if (model.afterpulsing_probability > 0.0) {
    const std::vector<double> after = Afterpulses(
        det, model.afterpulsing_probability, model.afterpulsing_tau_ns * 1e3 / bw_ps,
        static_cast<int>(std::llround(model.dead_time_ns * 1e3 / bw_ps)), period_bins, window_start);
    for (int b = 0; b < n; ++b) {
      det[b] += after[b];
      after_sum += after[b];
    }
  }
  std::copy(det.begin(), det.end(), out.begin());
  if (summary) {
    summary->expected_signal_counts += signal_sum;
    summary->expected_background_counts += background * n;
    summary->expected_afterpulse_counts += after_sum;
    summary->pile_up_loss += lambda_sum - (det_sum);  // absolute here; normalised by SimulateSensor
  }
}

void ConvolveIrf(const Irf& irf, const TimeAxis& time, std::span<double> histogram) {
  const IrfKernel k = IrfKernel::Make(irf, SecondsToPicoseconds(time.bin_width_s));
  if (k.identity()) return;
  std::vector<double> in(histogram.begin(), histogram.end());
  k.Apply<double>(in, histogram);
}

void ConvolveIrf(const Irf& irf, const TimeAxis& time, std::span<float> histograms) {
  const IrfKernel k = IrfKernel::Make(irf, SecondsToPicoseconds(time.bin_width_s));
  if (k.identity() || time.bins <= 0) return;
  const size_t n = time.bins;
  std::vector<float> in(n);
  for (size_t m = 0; m + n <= histograms.size(); m += n) {
    std::copy(histograms.begin() + m, histograms.begin() + m + n, in.begin());
    k.Apply<float>(in, histograms.subspan(m, n));
  }
}

Status SimulateSensor(const SensorModel& model, const SensorSimulationOptions& options, Capture* capture,
                      SensorSimulationSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  UMBRA_RETURN_IF_ERROR(options.Validate());
  UMBRA_RETURN_IF_ERROR(model.Validate());
  const int nm = capture->num_measurements(), n = capture->time.bins;
  if (capture->histograms.size() != static_cast<size_t>(nm) * n)
    return InvalidArgumentError(
        "sensor simulation: capture histograms do not match its geometry and time axis");
  if (!model.gain.empty() && model.gain.size() != static_cast<size_t>(nm))
    return InvalidArgumentError(
        fmt::format("sensor model: {} gains for {} measurements", model.gain.size(), nm));
  if (!model.time_offset_ps.empty() && model.time_offset_ps.size() != static_cast<size_t>(nm))
    return InvalidArgumentError(
        fmt::format("sensor model: {} time offsets for {} measurements", model.time_offset_ps.size(), nm));
  std::vector<SensorSimulationSummary> parts(nm);
  std::vector<std::uint32_t> counts(options.poisson ? static_cast<size_t>(nm) * n : 0);
  const int threads = ThreadCount(options.threads);
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads)
  for (int m = 0; m < nm; ++m) {
    std::vector<double> expected(n);
    ExpectedCounts(model, capture->time, m, capture->histogram(m), options.convolve_irf, expected, &parts[m]);
    std::span<float> h = capture->histogram(m);
    if (options.poisson) {
      Rng rng(options.seed, static_cast<std::uint64_t>(m));
      for (int b = 0; b < n; ++b) {
        std::uint32_t k = 0;
        if (expected[b] > 0.0) {
          std::poisson_distribution<std::uint64_t> poisson(expected[b]);
          k = static_cast<std::uint32_t>(std::min<std::uint64_t>(poisson(rng), 0xFFFFFFFFu));
        }
        counts[static_cast<size_t>(m) * n + b] = k;
        h[b] = static_cast<float>(k);
        parts[m].total_counts += k;
      }
    } else {
      for (int b = 0; b < n; ++b) {
        h[b] = static_cast<float>(expected[b]);
        parts[m].total_counts += expected[b];
      }
    }
  }
  capture->raw_counts = std::move(counts);
  capture->sensor_model = model;
  if (summary) {
    *summary = SensorSimulationSummary{};
    double lambda_total = 0.0;
    for (const auto& p : parts) {
      summary->expected_signal_counts += p.expected_signal_counts;
      summary->expected_background_counts += p.expected_background_counts;
      summary->expected_afterpulse_counts += p.expected_afterpulse_counts;
      summary->pile_up_loss += p.pile_up_loss;
      summary->total_counts += p.total_counts;
    }
    lambda_total = summary->expected_signal_counts + summary->expected_background_counts;
    summary->pile_up_loss = lambda_total > 0.0 ? summary->pile_up_loss / lambda_total : 0.0;
    summary->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------------------------
// Photon-by-photon sampling.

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

  // Signal (with IRF, offset, gain) + background per pulse.
  std::vector<double> lambda(expected_per_pulse.begin(), expected_per_pulse.end());
  if (options.apply_irf) ConvolveIrf(model.irf, time, std::span<double>(lambda));
  ShiftHistogram(lambda, model.time_offset_ps_at(measurement) / s.bin_width_ps_);
  const double pulses_per_exposure = model.laser_repetition_rate_hz * model.exposure_s;
  double total = 0.0;
  for (double& v : lambda) {
    v = std::max(0.0, v * model.gain_at(measurement) + model.background_counts_per_bin / pulses_per_exposure);
    total += v;
  }
  const double dark = model.dark_count_rate_hz / model.laser_repetition_rate_hz;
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

}  // namespace umbra::sim
