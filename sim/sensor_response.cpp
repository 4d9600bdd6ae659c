#include "sim/sensor_response.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <queue>
#include <random>

#include "core/thread_count.h"
#include "core/units.h"
#include "sim/internal/irf_kernel.h"
#include "sim/rng.h"

namespace umbra::sim {

Status SensorSimulationOptions::Validate() const {
  if (threads < 0) return InvalidArgumentError("sensor simulation: threads must be >= 0");
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------------------------
// Expected counts.

std::vector<double> Afterpulses(std::span<const double> det, double p, double tau_bins, int dead_bins,
                                int period_bins, int window_start, bool cascade) {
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
  for (int generation = 0; generation < (cascade ? 64 : 1); ++generation) {
    // response = p * K (circularly) applied to source, K the exponential kernel delayed by dead_bins:
    // y[j] = a y[j-1] + (1 - a) x[j - dead], periodic steady state.
    auto pass = [&](double y0) {
      double y = y0;
      int from = wrap(-static_cast<long>(dead_bins));  // j - dead_bins, wrapped, advanced without division
      for (int j = 0; j < period_bins; ++j) {
        y = a * y + (1.0 - a) * source[from];
        response[j] = y;
        if (++from == period_bins) from = 0;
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

namespace {

// The changes of successive laps of a fixed-point iteration around the period that converges
// geometrically. r, the ratio of a lap's change d to the one before (its projection on it),
// gives the change still to come, sum_{n >= 1} r^n d = d r / (1 - r); where successive changes point the
// same way and r is steady, one slow mode dominates and the iteration may jump over that rest (Aitken's
// extrapolation). After a start or a jump the first lap's change holds the jump: ratios from the third lap.
class GeometricTail {
 public:
  // Converged where the change to come is below relative * value + absolute in every bin.
  GeometricTail(size_t bins, double relative, double absolute)
      : before_(bins, 0.0), relative_(relative), absolute_(absolute) {}

  struct Lap {
    bool converged = false;
    double jump = 0.0;  // > 0: extrapolate by this many times the change
  };
  // The change `change` of the lap that gave `values`.
  Lap Next(std::span<const double> change, std::span<const double> values) {
    double worst = 0.0, along = 0.0, length = 0.0, length_before = 0.0;  // worst: change / allowed
    for (size_t j = 0; j < change.size(); ++j) {
      const double d = change[j];
      worst = std::max(worst, std::abs(d) / (relative_ * std::abs(values[j]) + absolute_));
      along += d * before_[j], length += d * d, length_before += before_[j] * before_[j];
      before_[j] = d;
    }
    ++laps_;
    const bool measured = laps_ >= 3 && length_before > 0.0;
    const double ratio = measured ? along / length_before : -1.0;
    const bool aligned = measured && along * along > kAligned * length * length_before;
    const double r = std::min(ratio, 0.999), tail = r > 0.0 ? r / (1.0 - r) : 0.0;
    Lap lap{worst * std::max(1.0, tail) < 1.0, 0.0};
    if (laps_ >= 4 && aligned && ratio > 0.5 && ratio < 1.0 &&
        std::abs(ratio - ratio_before_) < 0.03 * (1.0 - ratio))
      lap.jump = tail;
    ratio_before_ = ratio;
    return lap;
  }
  void Jumped() { laps_ = 0; }

 private:
  static constexpr double kAligned = 0.998;  // cosine^2 of successive changes that "point the same way"
  std::vector<double> before_;               // the last lap's change
  double relative_, absolute_;
  double ratio_before_ = -1.0;
  int laps_ = 0;  // since the start or the last jump
};

// The march's state after a whole lap: per step of the last `ring` steps (oldest first) the detections q,
// the pending afterpulses G and the chance that nothing arrived, and the early part E of the last step.
struct MarchState {
  std::vector<double> q, pending, none;
  double early = 0.0;
};

// Moves `state` on by `factor` times its change over the last lap (`from` the state a lap before):
// the geometric tail sum_{n >= 1} r^n d = d r / (1 - r) of a slowest mode that shrinks by r per lap.
void ExtrapolateLaps(const MarchState& from, double factor, MarchState& state) {
  auto extend = [factor](const std::vector<double>& a, std::vector<double>& b, double hi) {
    for (size_t j = 0; j < b.size(); ++j) b[j] = std::clamp(b[j] + factor * (b[j] - a[j]), 0.0, hi);
  };
  const double unbounded = std::numeric_limits<double>::infinity();
  extend(from.q, state.q, 1.0);
  extend(from.pending, state.pending, unbounded);
  extend(from.none, state.none, 1.0);
  state.early = std::max(0.0, state.early + factor * (state.early - from.early));
}

}  // namespace

StationaryDetections StationaryDetectionWithAfterpulses(std::span<const double> photons, int dead_bins,
                                                        int delay_bins, double p, double tau_bins,
                                                        const StationaryMarch& march) {
  // Marched bin by bin over successive periods (k the step, k mod P the bin), every quantity from earlier
  // steps, so one lap is one more pulse of the expected detector:
  //   G_k = sum_{s >= 0} q_{k-delay-s} (1 - a) a^s       afterpulses pending at k (the Afterpulses kernel)
  //   E_k = the part with s < delay, each term times the chance that nothing arrived since its recovery
  //   afterpulses_k = p (E_k + (1 - D_k) a^delay G_{k-delay}),  photons_k = (1 - e^{-lambda_k}) (1 - D_k)
  // with D_k the detections within the dead time before k. What can arrive since a recovery: photons and
  // the afterpulses of triggers at least two dead times back, p a^delay G_{k-delay} (the detector was alive
  // at the recovery, so nothing was detected within a dead time before or after the trigger).
  // Afterpulses pending over a tau of many periods make the laps converge slowly (by about a^P per lap);
  // where two successive laps shrink the change by the same ratio r, the march jumps over the rest of that
  // geometric series (Aitken's extrapolation on the whole state) and goes on from there. It stops when the
  // last lap's change, summed over its geometric tail, is below the march's tolerances in every bin.
  const int period = static_cast<int>(photons.size());
  StationaryDetections out{std::vector<double>(period, 0.0), std::vector<double>(period, 0.0)};
  if (period == 0) return out;
  const int delay = std::max(delay_bins, 0), before = std::max(dead_bins - 1, 0);
  const double a = std::exp(-1.0 / std::max(tau_bins, 1e-12)), a_delay = std::pow(a, delay);
  std::vector<double> no_photon(period);  // e^{-lambda_b}: no photon in bin b
  for (int b = 0; b < period; ++b) no_photon[b] = std::exp(-photons[b]);
  const long ring = std::max<long>({period, 2L * delay + 1, before + 1});
  // Per step: the detections, the pending afterpulses G, and the chance that nothing arrives.
  // (Steps before the first read the initial values: the ring is longer than any look back.)
  MarchState s{std::vector<double>(ring, 0.0), std::vector<double>(ring, 0.0),
               std::vector<double>(ring, 1.0)};
  std::vector<double>&q_at = s.q, &pending_at = s.pending, &none_at = s.none;
  long now = 0;  // k mod ring
  auto back = [&](long steps) { return now >= steps ? now - steps : now - steps + ring; };
  double pending = 0.0;
  double none_since = 1.0;      // the chance that nothing arrived over the last `delay` steps
  double dead = 0.0;            // detections over the last `before` steps
  double none_last_step = 1.0;  // the chance that nothing arrived in the step before
  std::vector<double> previous(period, -1.0), change(period);
  MarchState lap_before = s;
  GeometricTail tail(period, march.tolerance, march.absolute_tolerance);
  long& lap = out.laps;
  for (long k = 0; lap < march.max_laps; ++k) {
    const int b = static_cast<int>(k % period);
    const double recovered = q_at[back(delay)];  // detections whose dead time ends now
    pending = a * pending + (1.0 - a) * recovered;
    const double late = a_delay * pending_at[back(delay)];  // pending from triggers 2 delays back
    if (delay > 0)
      s.early = std::max(0.0, a * none_last_step * s.early + (1.0 - a) * recovered -
                                  (1.0 - a) * a_delay * q_at[back(2L * delay)] * none_since);
    const double alive = std::max(0.0, 1.0 - dead);
    const double after = p * ((delay > 0 ? s.early : 0.0) + alive * late);
    const double q = (1.0 - no_photon[b]) * alive + after;
    none_last_step = no_photon[b] * std::max(0.0, 1.0 - p * late);
    if (before > 0) dead = std::max(0.0, dead + q - q_at[back(before)]);
    const double leaving = none_at[back(delay)];
    q_at[now] = q, pending_at[now] = pending, none_at[now] = none_last_step;
    if (delay > 0)  // the window moves on by one step; recomputed once a lap against rounding
      none_since = leaving > 0.0 ? none_since * none_last_step / leaving : 0.0;
    if (++now == ring) now = 0;
    out.total[b] = q, out.afterpulses[b] = after;
    if (b != period - 1) continue;
    // A lap is complete: the state oldest first, its change, and the decision to stop or to jump.
    for (std::vector<double>* v : {&q_at, &pending_at, &none_at})
      std::rotate(v->begin(), v->begin() + now, v->end());
    now = 0;
    for (int j = 0; j < period; ++j) change[j] = out.total[j] - previous[j];
    previous = out.total;
    ++lap;
    const GeometricTail::Lap step = tail.Next(change, out.total);
    if (step.converged) break;
    if (march.extrapolate && step.jump > 0.0) {
      ExtrapolateLaps(lap_before, step.jump, s);
      tail.Jumped();
    }
    lap_before = s;
    // The running sums from the state (against rounding, and after an extrapolation).
    pending = pending_at[ring - 1], none_last_step = none_at[ring - 1];
    dead = 0.0;
    for (long j = 1; j <= before; ++j) dead += q_at[ring - j];
    none_since = 1.0;
    for (long j = 1; j <= delay; ++j) none_since *= none_at[ring - j];
  }
  return out;
}

namespace {

// The stationary detection probabilities q_b = arrive_b (1 - dead_b) of a non-paralysable detector on the
// periodic axis (see StationaryDetectionProbability), swept around the period until they repeat; bins
// marked `known` keep their q (measured detections). Returns dead_b, the probability that the detector is
// still dead from an earlier detection at bin b.
std::vector<double> SweepStationary(std::span<const double> arrive, const std::vector<bool>& known,
                                    int dead_bins, std::vector<double>& q) {
  const int p = static_cast<int>(q.size());
  std::vector<double> dead_at(p, 0.0);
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
      dead_at[b] = dead;
      const double next = known[b] ? q[b] : arrive[b] * (1.0 - dead);
      change = std::max(change, std::abs(next - q[b]));
      total += next - q[b];
      q[b] = next;
      partial += q[b] - q[(b - rest + p) % p];  // the window moves on by one bin
    }
    if (change < 1e-13) break;
  }
  return dead_at;
}

// Where a histogram's window lies in the laser period, in bins, and the dead time in bins.
struct PileUpWindow {
  double pulses = 0.0;   // over the exposure
  int start = 0;         // first bin of the window in the period
  int period_bins = 0;   // at least the window
  int dead_bins = 0;     // dead time rounded up to whole bins (Coates' convention: counts the own bin)
  double outside = 0.0;  // photons per pulse in each bin outside the window (background and dark counts)
  bool active = false;   // a dead time and pulses to pile up over

  static PileUpWindow Of(const SensorModel& model, const TimeAxis& time) {
    PileUpWindow w;
    const double bw_ps = SecondsToPicoseconds(time.bin_width_s);
    w.pulses = model.laser_repetition_rate_hz * model.exposure_s;
    w.period_bins =
        std::max(time.bins, static_cast<int>(std::llround(1e12 / model.laser_repetition_rate_hz / bw_ps)));
    w.start = static_cast<int>(std::llround(SecondsToPicoseconds(time.start_s) / bw_ps));
    w.dead_bins = static_cast<int>(std::ceil(model.dead_time_ns * 1e3 / bw_ps));
    w.active = model.dead_time_ns > 0.0 && w.pulses > 0.0;
    if (w.active)
      w.outside = (model.background_counts_per_bin + model.DarkCountsPerBin(time.bin_width_s)) / w.pulses;
    return w;
  }
};

// Replaces counts over the exposure by `map` (detections per pulse <-> photons per pulse) of them per pulse.
template <typename F>
void PerPulse(const PileUpWindow& w, std::span<double> counts, F&& map) {
  if (!w.active) return;
  std::vector<double> per_pulse(counts.size());
  for (size_t b = 0; b < counts.size(); ++b) per_pulse[b] = counts[b] / w.pulses;
  const std::vector<double> out = map(std::span<const double>(per_pulse));
  for (size_t b = 0; b < counts.size(); ++b) counts[b] = out[b] * w.pulses;
}

}  // namespace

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
  SweepStationary(arrive, std::vector<bool>(p, false), dead_bins, q);
  return std::vector<double>(q.begin() + window_start, q.begin() + window_start + n);
}

// A bin whose detections fill its live time (noise on a saturated detector) reads as this probability of a
// photon per pulse (about 21 photons), not infinity.
constexpr double kMostDetected = 1.0 - 1e-9;

std::vector<double> InvertStationaryDetection(std::span<const double> detections_per_pulse, int window_start,
                                              int period_bins, int dead_bins, double outside_per_bin) {
  // The window's detections are measured, so the dead fraction at each bin follows from them (and from the
  // outside bins, still swept with the forward relation); then lambda_b = -log(1 - q_b / (1 - dead_b)).
  const int n = static_cast<int>(detections_per_pulse.size());
  const int p = std::max(period_bins, n + std::max(window_start, 0));
  std::vector<double> arrive(p, -std::expm1(-outside_per_bin));
  std::vector<double> q(p, 0.0);
  std::vector<bool> known(p, false);
  for (int b = 0; b < n; ++b) {
    q[window_start + b] = std::max(0.0, detections_per_pulse[b]);
    known[window_start + b] = true;
  }
  const std::vector<double> dead = SweepStationary(arrive, known, dead_bins, q);
  std::vector<double> lambda(n);
  for (int b = 0; b < n; ++b) {
    const double live = 1.0 - dead[window_start + b];
    const double a = live > 0.0 ? q[window_start + b] / live : 1.0;
    lambda[b] = -std::log1p(-std::min(a, kMostDetected));
  }
  return lambda;
}

void ApplyPileUp(const SensorModel& model, const TimeAxis& time, std::span<double> counts) {
  const PileUpWindow w = PileUpWindow::Of(model, time);
  PerPulse(w, counts, [&](std::span<const double> photons) {
    return StationaryDetectionProbability(photons, w.start, w.period_bins, w.dead_bins, w.outside);
  });
}

void InvertPileUp(const SensorModel& model, const TimeAxis& time, std::span<double> counts) {
  const PileUpWindow w = PileUpWindow::Of(model, time);
  PerPulse(w, counts, [&](std::span<const double> detections) {
    return InvertStationaryDetection(detections, w.start, w.period_bins, w.dead_bins, w.outside);
  });
}

namespace {

// Replaces the photons of `counts` (signal and background over the exposure) by the detections, afterpulses
// included; returns the afterpulses among them.
std::vector<double> ApplyPileUpAndAfterpulses(const SensorModel& model, const TimeAxis& time,
                                              std::span<double> counts) {
  const int n = static_cast<int>(counts.size());
  const double p = model.afterpulsing_probability, bw_ps = SecondsToPicoseconds(time.bin_width_s);
  const double tau_bins = model.afterpulsing_tau_ns * 1e3 / bw_ps;
  const int delay_bins = static_cast<int>(std::llround(model.dead_time_ns * 1e3 / bw_ps));
  const PileUpWindow w = PileUpWindow::Of(model, time);
  if (p <= 0.0 || !w.active) {  // no afterpulses, or no dead time to lose them in
    ApplyPileUp(model, time, counts);
    std::vector<double> after = Afterpulses(counts, p, tau_bins, delay_bins, w.period_bins, w.start);
    for (int b = 0; b < n; ++b) counts[b] += after[b];
    return after;
  }
  std::vector<double> photons(std::max(w.period_bins, n + std::max(w.start, 0)), w.outside);
  for (int b = 0; b < n; ++b) photons[w.start + b] = counts[b] / w.pulses;
  const StationaryDetections d =
      StationaryDetectionWithAfterpulses(photons, w.dead_bins, delay_bins, p, tau_bins);
  std::vector<double> after(n);
  for (int b = 0; b < n; ++b) {
    counts[b] = d.total[w.start + b] * w.pulses;
    after[b] = d.afterpulses[w.start + b] * w.pulses;
  }
  return after;
}

}  // namespace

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
  // Dead time, pile-up and afterpulses per pulse, folded over the laser period.
  std::vector<double> det = x;
  const std::vector<double> after = ApplyPileUpAndAfterpulses(model, time, det);
  double det_sum = 0.0, after_sum = 0.0;
  for (int b = 0; b < n; ++b) det_sum += det[b] - after[b], after_sum += after[b];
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
  const int threads = ResolveThreadCount(options.threads);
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

}  // namespace umbra::sim
