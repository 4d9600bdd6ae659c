// Accuracy of the calibration estimators on photon-level simulated recordings (the photon sampler of the
// simulated tagger) of realistic settings, over many seeds: the figures of issue 11 (docs/calibration.md).
// Prints, per figure, the median and worst relative (or absolute) error against the truth and how often the
// reported 1-sigma uncertainty covers the truth (about 68 % expected) and the mean of the errors in their own
// sigmas (a bias shows as a mean beyond +-3 / sqrt(seeds)).
//   calibration_eval [seeds=40] [galvo_seeds=10] [short|raw]
// The recordings have the sizes of real ones (docs/calibration.md): an IRF recording of 3.6e6 counts (the
// measured jitter.mat holds 3.57e6), per-point direct returns of 1e4 counts (the LCT captures' per-point
// medians are 1.05e4 - 4.3e4), a T3 tail of 10 s (the HydraHarp T3 file's acquisition time). `short`: the
// IRF from 1e4 counts and a 2 s T3 tail, what short recordings give; `raw`: the IRF recordings' pile-up
// left uncorrected.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "calibration/afterpulse_tail_fit.h"
#include "calibration/galvo_fit.h"
#include "calibration/galvo_recording.h"
#include "calibration/inter_arrival_fit.h"
#include "calibration/irf_fit.h"
#include "core/units.h"
#include "sim/photon_sampler.h"
#include "sim/sensor_response.h"
#include "tests/calibration/galvo_truth.h"

namespace {

using namespace umbra;

struct Figure {
  std::string name, target;
  double limit;
  std::vector<double> errors;
  int covered = 0, with_sigma = 0;
  double sum_z = 0;  // of (estimate - truth) / sigma
  void Add(double error, double estimate, double truth, double sigma) {
    Add(error);
    ++with_sigma;
    if (std::abs(estimate - truth) <= sigma) ++covered;
    sum_z += (estimate - truth) / sigma;
  }
  void Add(double error) { errors.push_back(std::abs(error)); }  // a figure without an uncertainty
  // The seed of the largest error, its error in its own standard deviations and a note on it.
  int worst_seed = -1;
  double worst_z = 0.0;
  std::string worst_note{};
  // After Add: `z` the last error in its own standard deviations.
  int beyond_3_sigma = 0;
  void Track(int seed, double z, const std::string& note) {
    if (std::abs(z) > 3) ++beyond_3_sigma;
    if (errors.back() >= *std::max_element(errors.begin(), errors.end()))
      worst_seed = seed, worst_z = std::abs(z), worst_note = note;
  }
  void PrintWorst() const {
    if (worst_seed >= 0)
      std::printf("  worst seed of '%s': seed %d, %.2f sigma off; %s; %d of %zu seeds beyond 3 sigma\n",
                  name.c_str(), worst_seed, worst_z, worst_note.c_str(), beyond_3_sigma, errors.size());
  }
  void Print() const {
    if (errors.empty()) return;
    std::vector<double> e = errors;
    std::sort(e.begin(), e.end());
    const double worst = e.back(), median = e[e.size() / 2];
    std::printf("%-38s %-24s median %-9.4g worst %-9.4g %s", name.c_str(), target.c_str(), median, worst,
                worst <= limit ? "ok  " : "FAIL");
    if (with_sigma > 0)
      std::printf("  1-sigma coverage %2d/%d = %.0f %%, mean error %+.2f sigma (+-%.2f)", covered, with_sigma,
                  100.0 * covered / with_sigma, sum_z / with_sigma, 1 / std::sqrt(with_sigma));
    std::printf("\n");
  }
};

SensorModel Detector() {
  SensorModel m = SensorModel::Ideal();
  m.laser_repetition_rate_hz = 10e6;
  m.irf.model = IrfModel::kEmg;
  m.irf.sigma_ps = 20.0;  // jitter
  m.irf.tau_ps = 40.0;    // diffusion tail
  m.dead_time_ns = 40.0;
  m.afterpulsing_probability = 0.03;
  m.afterpulsing_tau_ns = 50.0;
  m.dark_count_rate_hz = 2000.0;
  return m;
}

// One direct return recorded photon by photon: the round trip `round_trip_ps` (sub-bin exact: the photons
// enter on a 1 ps axis, split linearly between two bins), `pulses` pulses of `photons_per_pulse`,
// histogrammed in the lab's 32 ps bins from `start_ps`, timed by the galvo kind's centroid estimator (ps,
// with its Poisson sigma).
struct TimedReturn {
  double ps, sigma_ps;
};
TimedReturn RecordedReturnPs(const SensorModel& detector, double round_trip_ps, double photons_per_pulse,
                             std::int64_t pulses, std::uint64_t seed) {
  constexpr double kStartPs = 7500.0, kFinePs = 1.0, kCoarsePs = 32.0;
  constexpr int kFine = 3200, kCoarse = 100;
  TimeAxis fine;
  fine.bins = kFine, fine.bin_width_s = kFinePs * 1e-12, fine.start_s = kStartPs * 1e-12;
  std::vector<double> signal(kFine, 0.0);
  // Bin k holds arrivals uniform over [k, k + 1) ps: a delta at x is split between the bins centred around
  // it.
  const double x = (round_trip_ps - kStartPs) / kFinePs - 0.5;
  const int k = static_cast<int>(std::floor(x));
  signal[k] += photons_per_pulse * (1.0 - (x - k));
  signal[k + 1] += photons_per_pulse * (x - k);
  sim::PhotonSamplerOptions o;
  o.seed = seed;
  auto sampler = sim::PhotonSampler::Create(signal, fine, detector, 0, o);
  if (!sampler.ok()) return {std::numeric_limits<double>::quiet_NaN(), 0.0};
  std::vector<sim::PhotonEvent> events;
  sampler->Next(pulses, &events);
  std::vector<double> h(kCoarse, 0.0);
  for (const sim::PhotonEvent& e : events) {
    const double b = std::floor((e.time_ps - kStartPs) / kCoarsePs);
    if (b >= 0 && b < kCoarse) h[static_cast<size_t>(b)] += 1.0;
  }
  const calibration::DirectReturnTime c = calibration::DirectReturnCentroid(h);
  return {kStartPs + c.bins * kCoarsePs, c.sigma_bins * kCoarsePs};
}

struct GalvoEvaluation {
  double rms_mm = 0, worst_mm = 0;
  calibration::GalvoFitSummary fit;
};

// A 16 x 16 calibration scan over +-2 V, 10^5 pulses of 1 % photons per step (about 10^3 counts); the time
// zero from one reference return at a known distance timed the same way (as record.txt's distance checks);
// the fit started from the data sheet's 4 deg/V and a 1.0 m distance. The time zero's sigma: the reference's
// Poisson sigma and the centroid's pixel locking, which depends on where in a bin a return falls and so
// scatters the steps' times beyond their Poisson sigma: the residuals' variance less the steps' mean
// Poisson variance.
std::optional<GalvoEvaluation> EvaluateGalvo(const SensorModel& detector, int seed) {
  const calibration::GalvoModel truth = testing::GalvoTruth();
  const drivers::GalvoGeometry g = truth.Geometry();
  const auto round_trip_ps = [&](double vx, double vy) { return truth.RoundTripPs(vx, vy); };
  // The reference: a known 8400 ps round trip recorded with 10^6 pulses.
  const double reference_ps = 8400.0 + 7.3 * seed;
  const TimedReturn reference = RecordedReturnPs(detector, reference_ps, 0.01, 1'000'000, 9000 + seed);
  std::vector<Eigen::Vector2d> volts;
  std::vector<double> times;
  std::vector<Eigen::Vector3d> points;
  double poisson_variance = 0;
  for (int i = 0; i < 16; ++i)
    for (int j = 0; j < 16; ++j) {
      const double vx = -2.0 + 4.0 * i / 15, vy = -2.0 + 4.0 * j / 15;
      const TimedReturn t =
          RecordedReturnPs(detector, round_trip_ps(vx, vy), 0.01, 100'000, 100'000ull * seed + 16 * i + j);
      if (std::isnan(t.ps)) continue;
      volts.emplace_back(vx, vy), times.push_back(t.ps);
      points.push_back(g.AnglesToWall(truth.Angles(vx, vy)));
      poisson_variance += t.sigma_ps * t.sigma_ps;
    }
  poisson_variance /= std::max<size_t>(1, times.size());
  calibration::GalvoFitOptions o;
  o.initial.mirror_position = Eigen::Vector3d(0.03, -0.02, -1.0);
  o.initial.mirror_separation_m = 0.012;
  o.initial.gain_x_deg_per_v = -4.0, o.initial.gain_y_deg_per_v = 4.0;
  o.initial.time_zero_ps = reference.ps - reference_ps;
  o.fit_separation = false, o.fit_tilt = false;
  auto fit = calibration::FitGalvo(volts, times, o);
  if (!fit.ok()) return std::nullopt;
  const double locking_variance =
      std::max(0.0, fit->rms_residual_ps * fit->rms_residual_ps - poisson_variance);
  o.time_zero_sigma_ps = std::sqrt(reference.sigma_ps * reference.sigma_ps + locking_variance);
  fit = calibration::FitGalvo(volts, times, o);
  if (!fit.ok()) return std::nullopt;
  GalvoEvaluation e;
  double sum = 0;
  for (size_t m = 0; m < points.size(); ++m) {
    const double d = (fit->wall_points[m] - points[m]).norm() * 1e3;
    sum += d * d, e.worst_mm = std::max(e.worst_mm, d);
  }
  e.rms_mm = std::sqrt(sum / points.size());
  e.fit = *fit;
  return e;
}

// Poisson deviance of `counts` against a fit's expected counts (over the bins the fit covers).
double Deviance(std::span<const double> counts, std::span<const double> model) {
  double d = 0.0;
  for (size_t k = 0; k < counts.size() && k < model.size(); ++k)
    if (model[k] > 0)
      d +=
          2.0 * ((counts[k] > 0 ? counts[k] * std::log(counts[k] / model[k]) : 0.0) - (counts[k] - model[k]));
  return d;
}

// Is a fit's miss a local minimum? The deviance of the free fit against that of the true shape (offset,
// counts and background refitted): the fit below the truth means the data themselves favour its shape.
std::string AgainstTruth(std::span<const double> t, std::span<const double> counts,
                         const calibration::IrfFitSummary& fit, const Irf& truth) {
  calibration::IrfFitOptions at_truth;
  at_truth.fix_shape = true;
  at_truth.shape = truth;
  auto f = calibration::FitIrf(t, counts, at_truth);
  if (!f.ok()) return "the truth's refit failed: " + f.status().message();
  const double free = Deviance(counts, fit.model_counts), fixed = Deviance(counts, f->model_counts);
  char line[200];
  std::snprintf(line, sizeof line, "deviance of the fit %.2f, at the true shape %.2f (%s)", free, fixed,
                free <= fixed + 1e-6 ? "the data favour the fit: noise, no local minimum"
                                     : "the truth fits better: a local minimum");
  return line;
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 40;
  const int galvo_seeds = argc > 2 ? std::atoi(argv[2]) : 10;
  const bool short_recordings = argc > 3 && std::string(argv[3]) == "short";
  const bool raw_pile_up = argc > 3 && std::string(argv[3]) == "raw";
  // 1 % photons per pulse at 10 MHz: 3.6e8 pulses (36 s) give the 3.6e6 counts of jitter.mat.
  const std::int64_t irf_pulses = short_recordings ? 1'000'000 : 360'000'000;
  const std::int64_t tail_pulses = short_recordings ? 20'000'000 : 100'000'000;
  const std::string irf_size = short_recordings ? "1e4 counts" : "3.6e6 counts";
  Figure fwhm{"IRF FWHM (EMG, " + irf_size + ")", "within 3 % relative", 0.03, {}};
  Figure fwhm2{"IRF FWHM (two EMGs, " + irf_size + ")", "within 3 % relative", 0.03, {}};
  Figure zero{"time zero (1e4 counts, 4 ps bins)", "within 1 ps (1/4 bin)", 1.0, {}};
  Figure zero16{"time zero (1e4 counts, 16 ps bins)", "within 4 ps (1/4 bin)", 4.0, {}};
  Figure dead{"dead time (1 MHz steady, 0.5 s)", "within 5 % relative", 0.05, {}};
  Figure after{"afterpulsing probability (same)", "within 10 % relative", 0.10, {}};
  Figure dark{"dark count rate (laser off, 2 s)", "within 5 % relative", 0.05, {}};
  Figure tail{
      short_recordings ? "afterpulsing from a T3 tail (5 %, 2 s)" : "afterpulsing from a T3 tail (5 %, 10 s)",
      "within 10 % relative",
      0.10,
      {}};
  Figure galvo{"galvo mapping rms (16x16, 1e3 counts)", "within 1 mm", 1.0, {}};
  Figure galvo_worst{"galvo mapping, worst point", "(1 mm, read per point)", 1.0, {}};
  Figure galvo_distance{"galvo mirror distance (mm)", "(no target; coverage)", 1e9, {}};
  Figure galvo_gain{"galvo gain x (relative)", "(no target; coverage)", 1e9, {}};
  const SensorModel truth = Detector();
  const double true_fwhm = truth.irf.fwhm_ps();
  for (int seed = 0; seed < seeds; ++seed) {
    // IRF and time zero: a direct return of 1 % photons per pulse at a known time, 4 ps bins.
    SensorModel m = truth;
    const std::int64_t pulses = 1'000'000;
    m.exposure_s = pulses / m.laser_repetition_rate_hz;
    TimeAxis time;
    time.bins = 400;
    time.bin_width_s = 4e-12;
    time.start_s = 2e-9;
    std::vector<double> per_pulse(time.bins, 0.0), t(time.bins);
    per_pulse[100] = 0.01;
    for (int k = 0; k < time.bins; ++k) t[k] = 2000.0 + (k + 0.5) * 4.0;
    const double centre = 2000.0 + 100.5 * 4.0;
    sim::PhotonSamplerOptions options;
    options.seed = 1000 + seed;
    auto h = sim::SampleHistogram(per_pulse, time, m, pulses, options);
    if (!h.ok()) return std::fprintf(stderr, "%s\n", h.status().message().c_str()), 1;
    if (!raw_pile_up) sim::InvertPileUp(m, time, *h);  // as the IRF recording's, below
    // The IRF recording: the same return (short: the same histogram, before its pile-up correction) over
    // `irf_pulses`.
    SensorModel long_exposure = m;
    long_exposure.exposure_s = irf_pulses / m.laser_repetition_rate_hz;
    options.seed = (short_recordings ? 1000 : 7000) + seed;
    auto hi = sim::SampleHistogram(per_pulse, time, long_exposure, irf_pulses, options);
    if (!hi.ok()) return 1;
    // At 1 % per pulse the dead time drops the response's later part by up to 1 % (Coates): at 3.6e6 counts
    // a -0.2 % FWHM bias, -3 sigma, and the time zeros come out early by 0.4 sigma. The recordings' pulses
    // and dead time are known, so their pile-up is corrected first (sim::InvertPileUp, reconstruction's
    // CoatesCorrect); `raw` leaves it in.
    if (!raw_pile_up) sim::InvertPileUp(long_exposure, time, *hi);
    auto irf = calibration::FitIrf(t, *hi);
    if (!irf.ok()) return std::fprintf(stderr, "%s\n", irf.status().message().c_str()), 1;
    fwhm.Add(irf->fwhm_ps / true_fwhm - 1, irf->fwhm_ps, true_fwhm, irf->fwhm_sigma_ps);
    // Two tails: a 25 ps fast and a 150 ps slow one holding 20 %.
    {
      SensorModel two = long_exposure;
      two.irf.model = IrfModel::kEmg2;
      two.irf.sigma_ps = 15.0;
      two.irf.tau_ps = 25.0;
      two.irf.tau2_ps = 150.0;
      two.irf.tail2_fraction = 0.2;
      options.seed = (short_recordings ? 4000 : 8000) + seed;
      auto h2 = sim::SampleHistogram(per_pulse, time, two, irf_pulses, options);
      if (!h2.ok()) return 1;
      if (!raw_pile_up) sim::InvertPileUp(two, time, *h2);
      calibration::IrfFitOptions o2;
      o2.model = IrfModel::kEmg2;
      auto f2 = calibration::FitIrf(t, *h2, o2);
      if (!f2.ok()) return std::fprintf(stderr, "%s\n", f2.status().message().c_str()), 1;
      const double truth2 = two.irf.fwhm_ps();
      fwhm2.Add(f2->fwhm_ps / truth2 - 1, f2->fwhm_ps, truth2, f2->fwhm_sigma_ps);
      fwhm2.Track(seed, (f2->fwhm_ps - truth2) / f2->fwhm_sigma_ps, AgainstTruth(t, *h2, *f2, two.irf));
    }
    calibration::IrfFitOptions fixed;
    fixed.fix_shape = true;
    fixed.shape = truth.irf;
    auto t0 = calibration::FitIrf(t, *h, fixed);
    if (!t0.ok()) return std::fprintf(stderr, "%s\n", t0.status().message().c_str()), 1;
    zero.Add(t0->irf.offset_ps - centre, t0->irf.offset_ps, centre, t0->uncertainty.offset_ps);
    {
      // The deviance at the true time zero (the fit's counts and background): above the fit's, the data
      // themselves put the return there.
      Irf at = t0->irf;
      at.offset_ps = centre;
      std::vector<double> model(t0->model_counts.size());
      for (size_t k = 0; k < model.size(); ++k)
        model[k] = t0->model_counts[k] > 0
                       ? calibration::IrfModelCounts(at, t[k], 4.0, t0->total_counts, t0->background)
                       : 0.0;
      char note[200];
      std::snprintf(note, sizeof note, "deviance of the fit %.2f, at the true time zero %.2f",
                    Deviance(*h, t0->model_counts), Deviance(*h, model));
      zero.Track(seed, (t0->irf.offset_ps - centre) / t0->uncertainty.offset_ps, note);
    }
    // The same direct return in 16 ps bins (the LCT processing's bins): the return at bin 25's centre.
    {
      TimeAxis coarse = time;
      coarse.bins = 100;
      coarse.bin_width_s = 16e-12;
      std::vector<double> coarse_pulse(coarse.bins, 0.0), tc(coarse.bins);
      coarse_pulse[25] = 0.01;
      for (int k = 0; k < coarse.bins; ++k) tc[k] = 2000.0 + (k + 0.5) * 16.0;
      const double coarse_centre = 2000.0 + 25.5 * 16.0;
      options.seed = 5000 + seed;
      auto hc = sim::SampleHistogram(coarse_pulse, coarse, m, pulses, options);
      if (!hc.ok()) return 1;
      if (!raw_pile_up) sim::InvertPileUp(m, coarse, *hc);
      auto tz = calibration::FitIrf(tc, *hc, fixed);
      if (!tz.ok()) return std::fprintf(stderr, "%s\n", tz.status().message().c_str()), 1;
      zero16.Add(tz->irf.offset_ps - coarse_centre, tz->irf.offset_ps, coarse_centre,
                 tz->uncertainty.offset_ps);
    }

    // Dead time and afterpulsing under steady light of 1 MHz primary photons.
    auto times = sim::SampleSteadyLightTimes(truth, 1e6, 5'000'000, 2000 + seed);
    if (!times.ok()) return 1;
    auto gaps = calibration::FitInterArrival(
        calibration::InterArrivalHistogram::FromTimes(*times, 100.0, 200'000), {}, "sim steady");
    if (!gaps.ok()) return std::fprintf(stderr, "%s\n", gaps.status().message().c_str()), 1;
    dead.Add(gaps->dead_time_ns / truth.dead_time_ns - 1, gaps->dead_time_ns, truth.dead_time_ns,
             gaps->dead_time_sigma_ns);
    after.Add(gaps->afterpulsing_probability / truth.afterpulsing_probability - 1,
              gaps->afterpulsing_probability, truth.afterpulsing_probability, gaps->afterpulsing_sigma);

    // Dark counts: the laser off for 2 s.
    SensorModel off = truth;
    off.dark_count_rate_hz = 5000.0;
    auto dark_times = sim::SampleSteadyLightTimes(off, 0.0, 20'000'000, 3000 + seed);
    if (!dark_times.ok()) return 1;
    auto d = calibration::FitInterArrival(
        calibration::InterArrivalHistogram::FromTimes(*dark_times, 2000.0, 200'000), {}, "sim dark");
    if (!d.ok()) return std::fprintf(stderr, "%s\n", d.status().message().c_str()), 1;
    dark.Add(d->rate_hz / off.dark_count_rate_hz - 1, d->rate_hz, off.dark_count_rate_hz, d->rate_sigma_hz);

    // Afterpulsing from the tail after a strong peak: T3 microtimes over the whole period (100 ps bins),
    // 5 % photons per pulse for `tail_pulses`.
    {
      TimeAxis period;
      period.bins = 1000, period.bin_width_s = 100e-12, period.start_s = 0.0;
      std::vector<double> peak(period.bins, 0.0);
      peak[100] = 0.05;
      SensorModel exposed = truth;
      exposed.exposure_s = tail_pulses / truth.laser_repetition_rate_hz;
      options.seed = 6000 + seed;
      auto ht = sim::SampleHistogram(peak, period, exposed, tail_pulses, options);
      if (!ht.ok()) return 1;
      calibration::AfterpulseTailFitOptions to;
      to.dead_time_ns = truth.dead_time_ns;
      to.period_ps = 1e12 / truth.laser_repetition_rate_hz;
      to.pulses = static_cast<double>(tail_pulses);
      auto t = calibration::FitAfterpulseTail(*ht, 100.0, to, "sim T3");
      if (!t.ok()) return std::fprintf(stderr, "%s\n", t.status().message().c_str()), 1;
      tail.Add(t->probability / truth.afterpulsing_probability - 1, t->probability,
               truth.afterpulsing_probability, t->probability_sigma);
    }
  }
  for (int seed = 0; seed < galvo_seeds; ++seed) {
    const auto e = EvaluateGalvo(truth, seed);
    if (!e) return std::fprintf(stderr, "galvo fit failed (seed %d)\n", seed), 1;
    const calibration::GalvoModel t = testing::GalvoTruth();
    galvo.Add(e->rms_mm);
    galvo_worst.Add(e->worst_mm);
    galvo_distance.Add((e->fit.model.mirror_position.z() - t.mirror_position.z()) * 1e3,
                       e->fit.model.mirror_position.z(), t.mirror_position.z(),
                       e->fit.uncertainty.mirror_position.z());
    galvo_gain.Add(e->fit.model.gain_x_deg_per_v / t.gain_x_deg_per_v - 1, e->fit.model.gain_x_deg_per_v,
                   t.gain_x_deg_per_v, e->fit.uncertainty.gain_x_deg_per_v);
  }
  std::printf(
      "calibration accuracy over %d seeds (truth: EMG sigma 20 ps tau 40 ps = FWHM %.2f ps, dead time "
      "40 ns, afterpulsing 3 %% tau 50 ns, 10 MHz)\n",
      seeds, true_fwhm);
  for (const Figure* f : {&fwhm, &fwhm2, &zero, &zero16, &dead, &after, &dark, &tail}) f->Print();
  for (const Figure* f : {&fwhm2, &zero}) f->PrintWorst();
  if (galvo_seeds > 0) {
    std::printf("galvo over %d seeds (16 x 16 steps, 32 ps bins, two mirrors 12 mm apart, tilt 0.8 deg):\n",
                galvo_seeds);
    for (const Figure* f : {&galvo, &galvo_worst, &galvo_distance, &galvo_gain}) f->Print();
  }
  return 0;
}
