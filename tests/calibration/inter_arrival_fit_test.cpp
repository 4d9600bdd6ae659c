// The inter-arrival estimator on recordings the photon sampler made photon by photon with known truth.
#include "calibration/inter_arrival_fit.h"

#include <gtest/gtest.h>

#include "sim/photon_sampler.h"
#include "tests/calibration/test_detector.h"

namespace umbra::calibration {
namespace {

InterArrivalHistogram Record(const SensorModel& m, double rate_hz, double seconds, std::uint64_t seed) {
  auto times = sim::SampleSteadyLightTimes(m, rate_hz, static_cast<std::int64_t>(seconds * 1e7), seed);
  EXPECT_TRUE(times.ok()) << times.status().message();
  return InterArrivalHistogram::FromTimes(*times, 100.0, 200'000);
}

TEST(InterArrivalFit, RecoversDeadTimeAfterpulsingAndRateUnderSteadyLight) {
  const SensorModel truth = testing::CalibrationDetector();
  const double rate = 1e6;
  const InterArrivalHistogram h = Record(truth, rate, 0.5, 3);
  auto fit = FitInterArrival(h, {}, "sim");
  ASSERT_TRUE(fit.ok()) << fit.status().message();
  const double primary = rate + truth.dark_count_rate_hz;
  EXPECT_NEAR(fit->dead_time_ns, 40.0, 4 * fit->dead_time_sigma_ns + 1e-3) << fit->BriefReport();
  EXPECT_NEAR(fit->rate_hz, primary, 4 * fit->rate_sigma_hz) << fit->BriefReport();
  EXPECT_NEAR(fit->afterpulsing_probability, 0.03, 4 * fit->afterpulsing_sigma) << fit->BriefReport();
  EXPECT_NEAR(fit->afterpulsing_tau_ns, 50.0, 4 * fit->afterpulsing_tau_sigma_ns) << fit->BriefReport();
  // The figures of the issue: afterpulsing within 10 %, dead time within 5 %.
  EXPECT_LT(std::abs(fit->afterpulsing_probability / 0.03 - 1), 0.1);
  EXPECT_LT(std::abs(fit->dead_time_ns / 40.0 - 1), 0.05);
  EXPECT_LT(fit->afterpulsing_sigma, 0.003);
  EXPECT_LT(fit->reduced_chi2, 1.5);
}

TEST(InterArrivalFit, StrongAfterpulsingAtAHighRateWithALongDeadTime) {
  // The gap model is the sampler's renewal process but for two afterpulses pending at one recovery (a fresh
  // one and a pre-empted one that outlived the dead time), a share p pi c of the recoveries, c = r tau / (1 +
  // r tau) e^{-d / tau}: 0.2 % here (30 % afterpulsing, a 100 ns dead time, 3 MHz, r tau = 0.15 of the fit's
  // limit 0.2). p and tau stay within their sigma (docs/calibration.md: the bias at 3.9 MHz).
  SensorModel truth = testing::CalibrationDetector();
  truth.afterpulsing_probability = 0.3;
  truth.dead_time_ns = 100.0;
  for (std::uint64_t seed : {7u, 8u, 9u}) {
    auto fit = FitInterArrival(Record(truth, 3e6, 0.5, seed), {}, "sim");
    ASSERT_TRUE(fit.ok()) << fit.status().message();
    EXPECT_NEAR(fit->afterpulsing_probability, 0.3, 3 * fit->afterpulsing_sigma) << fit->BriefReport();
    EXPECT_NEAR(fit->afterpulsing_tau_ns, 50.0, 3 * fit->afterpulsing_tau_sigma_ns) << fit->BriefReport();
    EXPECT_NEAR(fit->dead_time_ns, 100.0, 4 * fit->dead_time_sigma_ns + 1e-3) << fit->BriefReport();
    EXPECT_LT(fit->reduced_chi2, 1.3) << fit->BriefReport();
  }
}

TEST(InterArrivalFit, DarkCountRateFromALaserOffRecording) {
  SensorModel truth = testing::CalibrationDetector();
  truth.dark_count_rate_hz = 20'000.0;
  const InterArrivalHistogram h = Record(truth, 0.0, 1.0, 5);
  auto fit = FitInterArrival(h, {}, "sim");
  ASSERT_TRUE(fit.ok()) << fit.status().message();
  EXPECT_NEAR(fit->rate_hz, 20'000.0, 4 * fit->rate_sigma_hz) << fit->BriefReport();
  EXPECT_LT(std::abs(fit->rate_hz / 20'000.0 - 1), 0.05) << fit->BriefReport();
}

TEST(InterArrivalFit, TooFewCountsSaysWhatIsNeeded) {
  const InterArrivalHistogram h = Record(testing::CalibrationDetector(), 1e4, 0.01, 1);
  auto fit = FitInterArrival(h, {}, "short.ptu");
  ASSERT_FALSE(fit.ok());
  EXPECT_NE(fit.status().message().find("short.ptu: too few counts"), std::string::npos)
      << fit.status().message();
}

TEST(InterArrivalFit, PulsedLightIsNotSteady) {
  // A pulsed return (all photons in one 1 ns slot of the 100 ns period): the gaps bunch at whole periods.
  const SensorModel m = testing::CalibrationDetector();
  TimeAxis time{};
  time.bins = 1000;
  time.bin_width_s = 100e-12;
  time.start_s = 0;
  std::vector<double> per_pulse(time.bins, 0.0);
  for (int b = 300; b < 310; ++b) per_pulse[b] = 0.01;
  auto sampler = sim::PhotonSampler::Create(per_pulse, time, m, 0, {});
  ASSERT_TRUE(sampler.ok());
  std::vector<sim::PhotonEvent> events;
  sampler->Next(5'000'000, &events);
  std::vector<double> times;
  for (const auto& e : events) times.push_back(e.pulse * 1e5 + e.time_ps);
  auto fit = FitInterArrival(InterArrivalHistogram::FromTimes(times, 100.0, 200'000), {}, "pulsed.ptu");
  ASSERT_FALSE(fit.ok());
  EXPECT_NE(fit.status().message().find("no steady light"), std::string::npos) << fit.status().message();
}

}  // namespace
}  // namespace umbra::calibration
