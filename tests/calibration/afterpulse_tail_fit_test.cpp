// Afterpulsing from the tail after a strong peak, on T3 histograms made photon by photon by the simulated
// tagger's PhotonSampler (the microtimes over the whole 100 ns period) with known truth.
#include "calibration/afterpulse_tail_fit.h"

#include <gtest/gtest.h>

#include "core/units.h"
#include "sim/photon_sampler.h"

namespace umbra::calibration {
namespace {

constexpr int kBins = 1000;  // 100 ps bins over the 100 ns period at 10 MHz

SensorModel Detector(double probability) {
  SensorModel m = SensorModel::Ideal();
  m.irf.model = IrfModel::kEmg;
  m.irf.sigma_ps = 20, m.irf.tau_ps = 40;
  m.dead_time_ns = 40;
  m.afterpulsing_probability = probability;
  m.afterpulsing_tau_ns = 50;
  m.dark_count_rate_hz = 2000;
  return m;
}

std::vector<double> T3Histogram(const SensorModel& m, double per_pulse, std::int64_t pulses, unsigned seed) {
  const TimeAxis axis{kBins, PicosecondsToSeconds(100.0), 0.0, false};
  std::vector<double> signal(kBins, 0.0);
  signal[100] = per_pulse;  // the strong peak at 10 ns
  sim::PhotonSamplerOptions o;
  o.seed = seed;
  SensorModel exposed = m;
  exposed.exposure_s = pulses / m.laser_repetition_rate_hz;
  auto h = sim::SampleHistogram(signal, axis, exposed, pulses, o);
  EXPECT_TRUE(h.ok()) << h.status().message();
  return h.ok() ? *h : std::vector<double>(kBins, 0.0);
}

AfterpulseTailFitOptions Options(double pulses) {
  AfterpulseTailFitOptions o;
  o.pulses = pulses;
  o.dead_time_ns = 40;
  o.period_ps = 1e5;
  return o;
}

TEST(AfterpulseTailFit, ProbabilityAndDelayFromTheTailAfterAStrongPeak) {
  // 5 % photons per pulse for 2 s: 1e6 peak counts, about 3e4 afterpulses in the tail.
  for (unsigned seed : {1u, 2u, 3u}) {
    const std::vector<double> h = T3Histogram(Detector(0.03), 0.05, 20'000'000, seed);
    auto s = FitAfterpulseTail(h, 100.0, Options(2e7), "sim T3");
    ASSERT_TRUE(s.ok()) << s.status().message();
    EXPECT_NEAR(s->probability, 0.03, 0.003) << s->BriefReport();  // within 10 %
    EXPECT_NEAR(s->probability, 0.03, 4 * s->probability_sigma) << s->BriefReport();
    EXPECT_NEAR(s->tau_ns, 50, 4 * s->tau_sigma_ns) << s->BriefReport();
    EXPECT_LT(s->reduced_chi2, 1.3) << s->BriefReport();
  }
  // No afterpulsing: p consistent with zero.
  const std::vector<double> h = T3Histogram(Detector(0.0), 0.05, 5'000'000, 4);
  auto s = FitAfterpulseTail(h, 100.0, Options(5e6), "sim T3");
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_LT(s->probability, 3 * s->probability_sigma + 1e-4) << s->BriefReport();
}

TEST(AfterpulseTailFit, StrongAfterpulsingAtAHighRateWithALongDeadTime) {
  // 30 % afterpulsing behind a peak detected in a quarter of the pulses (1 s), a 60 ns dead time: an
  // afterpulse is lost in a later detection's dead time. The fit's model is the simulator's
  // (sim::ExpectedCounts); the unblocked one it replaced found p = 0.271 +- 0.003 and tau = 45.6 ns here.
  // What remains is the shared model's own mismatch against the sampler at this rate: over 12 seeds p is
  // -2.3 +- 0.3 sigma low (-2.3 % of p; docs/calibration.md), so the bound is 4 sigma and 5 %.
  SensorModel m = Detector(0.3);
  m.dead_time_ns = 60;
  AfterpulseTailFitOptions o = Options(1e7);
  o.dead_time_ns = 60;
  for (unsigned seed : {11u, 12u}) {
    const std::vector<double> h = T3Histogram(m, 0.3, 10'000'000, seed);
    auto s = FitAfterpulseTail(h, 100.0, o, "sim T3");
    ASSERT_TRUE(s.ok()) << s.status().message();
    EXPECT_NEAR(s->probability, 0.3, 4 * s->probability_sigma) << s->BriefReport();
    EXPECT_NEAR(s->probability, 0.3, 0.015) << s->BriefReport();
    EXPECT_NEAR(s->tau_ns, 50, 4 * s->tau_sigma_ns) << s->BriefReport();
    EXPECT_LT(s->reduced_chi2, 1.3) << s->BriefReport();
  }
}

TEST(AfterpulseTailFit, RecordingsThatCannotSupportItSayWhatIsNeeded) {
  // A weak peak (0.1 % for 0.1 s: 1000 counts).
  const std::vector<double> weak = T3Histogram(Detector(0.03), 0.001, 1'000'000, 5);
  auto s = FitAfterpulseTail(weak, 100.0, Options(1e6), "weak.ptu");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("strong peak"), std::string::npos) << s.status().message();
  // A window shorter than the period.
  const std::vector<double> cut(weak.begin(), weak.begin() + 500);
  s = FitAfterpulseTail(cut, 100.0, Options(1e6), "cut.ptu");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("whole period"), std::string::npos) << s.status().message();
  // No dead time known.
  AfterpulseTailFitOptions o = Options(1e6);
  o.dead_time_ns = 0;
  EXPECT_NE(FitAfterpulseTail(weak, 100.0, o, "x").status().message().find("--kind deadtime"),
            std::string::npos);
}

}  // namespace
}  // namespace umbra::calibration
