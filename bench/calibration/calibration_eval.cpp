// Accuracy of the calibration estimators on photon-level simulated recordings (the photon sampler of the
// simulated tagger) of realistic settings, over many seeds: the figures of issue 11 (docs/calibration.md).
// Prints, per figure, the median and worst relative (or absolute) error against the truth and how often the
// reported 1-sigma uncertainty covers the truth (about 68 % expected).
//   calibration_eval [seeds=40]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "calibration/inter_arrival_fit.h"
#include "calibration/irf_fit.h"
#include "sim/photon_sampler.h"

namespace {

using namespace umbra;

struct Figure {
  std::string name, target;
  double limit;
  std::vector<double> errors;
  int covered = 0;
  void Add(double error, double estimate, double truth, double sigma) {
    errors.push_back(std::abs(error));
    if (std::abs(estimate - truth) <= sigma) ++covered;
  }
  void Print() const {
    std::vector<double> e = errors;
    std::sort(e.begin(), e.end());
    const double worst = e.back(), median = e[e.size() / 2];
    std::printf("%-34s %-22s median %-9.4g worst %-9.4g %s  1-sigma coverage %2d/%zu = %.0f %%\n",
                name.c_str(), target.c_str(), median, worst, worst <= limit ? "ok  " : "FAIL", covered,
                e.size(), 100.0 * covered / e.size());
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

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 40;
  Figure fwhm{"IRF FWHM (EMG, 1 % per pulse, 0.1 s)", "within 3 % relative", 0.03, {}};
  Figure fwhm2{"IRF FWHM (two EMGs, same)", "within 3 % relative", 0.03, {}};
  Figure zero{"time zero (fixed shape, 4 ps bins)", "within 1 ps (1/4 bin)", 1.0, {}};
  Figure zero16{"time zero (fixed shape, 16 ps bins)", "within 4 ps (1/4 bin)", 4.0, {}};
  Figure dead{"dead time (1 MHz steady, 0.5 s)", "within 5 % relative", 0.05, {}};
  Figure after{"afterpulsing probability (same)", "within 10 % relative", 0.10, {}};
  Figure dark{"dark count rate (laser off, 2 s)", "within 5 % relative", 0.05, {}};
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
    auto irf = calibration::FitIrf(t, *h);
    if (!irf.ok()) return std::fprintf(stderr, "%s\n", irf.status().message().c_str()), 1;
    fwhm.Add(irf->fwhm_ps / true_fwhm - 1, irf->fwhm_ps, true_fwhm, irf->fwhm_sigma_ps);
    // Two tails: a 25 ps fast and a 150 ps slow one holding 20 %.
    {
      SensorModel two = m;
      two.irf.model = IrfModel::kEmg2;
      two.irf.sigma_ps = 15.0;
      two.irf.tau_ps = 25.0;
      two.irf.tau2_ps = 150.0;
      two.irf.tail2_fraction = 0.2;
      options.seed = 4000 + seed;
      auto h2 = sim::SampleHistogram(per_pulse, time, two, pulses, options);
      if (!h2.ok()) return 1;
      calibration::IrfFitOptions o2;
      o2.model = IrfModel::kEmg2;
      auto f2 = calibration::FitIrf(t, *h2, o2);
      if (!f2.ok()) return std::fprintf(stderr, "%s\n", f2.status().message().c_str()), 1;
      const double truth2 = two.irf.fwhm_ps();
      fwhm2.Add(f2->fwhm_ps / truth2 - 1, f2->fwhm_ps, truth2, f2->fwhm_sigma_ps);
    }
    calibration::IrfFitOptions fixed;
    fixed.fix_shape = true;
    fixed.shape = truth.irf;
    auto t0 = calibration::FitIrf(t, *h, fixed);
    if (!t0.ok()) return std::fprintf(stderr, "%s\n", t0.status().message().c_str()), 1;
    zero.Add(t0->irf.offset_ps - centre, t0->irf.offset_ps, centre, t0->uncertainty.offset_ps);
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
  }
  std::printf(
      "calibration accuracy over %d seeds (truth: EMG sigma 20 ps tau 40 ps = FWHM %.2f ps, dead time "
      "40 ns, afterpulsing 3 %% tau 50 ns, 10 MHz)\n",
      seeds, true_fwhm);
  for (const Figure* f : {&fwhm, &fwhm2, &zero, &zero16, &dead, &after, &dark}) f->Print();
  return 0;
}
