#include <gtest/gtest.h>

#include <cmath>

#include "core/units.h"
#include "sim/sensor_response.h"

namespace umbra::sim {
namespace {

Capture Flat(int measurements_side, int bins, float value, double bin_width_ps = 100.0) {
  Capture c = Capture::Zeros(ScanGeometry::ConfocalGrid({measurements_side, measurements_side}, 1.0),
                             TimeAxis{bins, PicosecondsToSeconds(bin_width_ps), 0.0, false});
  std::fill(c.histograms.begin(), c.histograms.end(), value);
  return c;
}

TEST(SensorSimulation, PoissonCountsHaveTheExpectedMeanAndVariance) {
  Capture c = Flat(32, 64, 5.0f);
  SensorSimulationOptions o;
  o.seed = 11;
  ASSERT_TRUE(SimulateSensor(SensorModel::Ideal(), o, &c).ok());
  ASSERT_EQ(c.raw_counts.size(), c.histograms.size());
  double mean = 0, var = 0;
  for (auto k : c.raw_counts) mean += k;
  mean /= c.raw_counts.size();
  for (auto k : c.raw_counts) var += (k - mean) * (k - mean);
  var /= c.raw_counts.size() - 1;
  const double n = c.raw_counts.size();  // 65536 samples
  EXPECT_NEAR(mean, 5.0, 5 * std::sqrt(5.0 / n));
  EXPECT_NEAR(var, 5.0, 5 * 5.0 * std::sqrt(2.0 / n));
  EXPECT_EQ(c.histograms[7], static_cast<float>(c.raw_counts[7]));
  ASSERT_TRUE(c.sensor_model.has_value());
}

TEST(SensorSimulation, DeterministicForASeedAndIndependentOfThreads) {
  Capture a = Flat(8, 32, 3.0f), b = a, d = a;
  SensorSimulationOptions o;
  o.seed = 5;
  o.threads = 1;
  ASSERT_TRUE(SimulateSensor(SensorModel{}, o, &a).ok());
  o.threads = 2;
  ASSERT_TRUE(SimulateSensor(SensorModel{}, o, &b).ok());
  EXPECT_EQ(a.raw_counts, b.raw_counts);
  o.seed = 6;
  ASSERT_TRUE(SimulateSensor(SensorModel{}, o, &d).ok());
  EXPECT_NE(a.raw_counts, d.raw_counts);
}

TEST(SensorSimulation, GainOffsetBackgroundAndDarkCountsInTheExpectation) {
  SensorModel m = SensorModel::Ideal();
  m.gain = {2.0};
  m.time_offset_ps = {250.0};  // 2.5 bins of 100 ps
  m.background_counts_per_bin = 0.5;
  m.dark_count_rate_hz = 1000.0;
  m.exposure_s = 0.5;
  const TimeAxis t{64, PicosecondsToSeconds(100.0), 0.0, false};
  std::vector<float> in(64, 0.0f);
  in[10] = 100.0f;
  std::vector<double> out(64);
  ExpectedCounts(m, t, 0, in, true, out);
  const double base = 0.5 + 1000.0 * 100e-12 * 10e6 * 0.5;  // background + dark per bin
  EXPECT_NEAR(out[0], base, 1e-12);
  EXPECT_NEAR(out[12] - base, 0.5 * 200.0, 1e-9);  // 2.5 bins: split between bins 12 and 13
  EXPECT_NEAR(out[13] - base, 0.5 * 200.0, 1e-9);
}

// With nothing before the window and a dead time that covers the rest of it (at most one detection per
// pulse) but ends before the next pulse's window, the steady-state pile-up is Coates', dead-time convention
// included (dead_bins counts the own bin). With a shorter dead time Coates' exp(-sum lambda) is the
// paralysable detector's; the non-paralysable one (the photon sampler's) is alive more often.
TEST(SensorSimulation, StationaryPileUpIsCoatesWithinOnePulse) {
  const std::vector<double> lambda(32, 0.04);
  for (int dead_bins : {1, 5, 20, 40, 1000}) {
    const std::vector<double> coates = CoatesDetectionProbability(lambda, dead_bins);
    const std::vector<double> steady = StationaryDetectionProbability(lambda, 10, 2000, dead_bins, 0.0);
    ASSERT_EQ(steady.size(), coates.size());
    for (size_t b = 0; b < coates.size(); ++b) {
      if (dead_bins == 1 || dead_bins >= 32)
        EXPECT_NEAR(steady[b], coates[b], 1e-12) << dead_bins << " " << b;
      else
        EXPECT_GE(steady[b], coates[b] - 1e-15) << dead_bins << " " << b;
    }
  }
}

TEST(SensorSimulation, PileUpFollowsCoates) {
  // A dead time longer than the window: at most one detection per pulse, exp(-sum_{j<b} l_j)(1 - exp(-l_b)).
  const int n = 32;
  std::vector<double> lambda(n, 0.05);
  const std::vector<double> p = CoatesDetectionProbability(lambda, 1000);
  for (int b = 0; b < n; ++b) EXPECT_NEAR(p[b], std::exp(-0.05 * b) * (1 - std::exp(-0.05)), 1e-12);
  // Without dead time (dead_bins 0 or 1: only the own bin) it is 1 - exp(-l).
  const std::vector<double> q = CoatesDetectionProbability(lambda, 1);
  for (int b = 0; b < n; ++b) EXPECT_NEAR(q[b], 1 - std::exp(-0.05), 1e-12);
  // In the expected counts: high flux is distorted toward early bins and loses counts.
  SensorModel m = SensorModel::Ideal();
  m.dead_time_ns = 50;
  m.exposure_s = 1e-3;  // 1e4 pulses
  const TimeAxis t{n, PicosecondsToSeconds(100.0), 0.0, false};
  std::vector<float> in(n, 500.0f);  // 0.05 per pulse and bin
  std::vector<double> out(n);
  SensorSimulationSummary s;
  ExpectedCounts(m, t, 0, in, false, out, &s);
  for (int b = 0; b < n; ++b) EXPECT_NEAR(out[b], 1e4 * p[b], 1e-6);
  EXPECT_GT(s.pile_up_loss, 0.0);
}

TEST(SensorSimulation, AfterpulsingAddsTheExpectedFraction) {
  // The window covers the whole laser period: every afterpulse lands in it. With cascades the afterpulses
  // are a fraction p of all detections: A = p (S + A).
  SensorModel m = SensorModel::Ideal();
  m.afterpulsing_probability = 0.1;
  m.afterpulsing_tau_ns = 5.0;
  m.laser_repetition_rate_hz = 1e8;  // 10 ns period = 100 bins of 100 ps
  const TimeAxis t{100, PicosecondsToSeconds(100.0), 0.0, false};
  std::vector<float> in(100, 0.0f);
  in[5] = 1000.0f;
  std::vector<double> out(100);
  SensorSimulationSummary s;
  ExpectedCounts(m, t, 0, in, false, out, &s);
  double total = 0;
  for (double v : out) total += v;
  EXPECT_NEAR(s.expected_afterpulse_counts, 1000.0 * 0.1 / 0.9, 1e-6 * 1000);
  EXPECT_NEAR(total, 1000.0 / 0.9, 1e-3);
  // Afterpulses come after the detection: bins before 5 get only the wrapped tail of earlier periods.
  EXPECT_GT(out[6], out[4]);
}

TEST(SensorSimulation, IrfConvolutionConservesCountsAndAddsWidth) {
  Irf irf;
  irf.model = IrfModel::kEmg;
  irf.sigma_ps = 30;
  irf.tau_ps = 80;
  const TimeAxis t{256, PicosecondsToSeconds(8.0), 0.0, false};
  std::vector<double> h(256, 0.0);
  h[60] = 1.0;
  ConvolveIrf(irf, t, std::span<double>(h));
  double sum = 0, mean = 0, var = 0;
  for (int b = 0; b < 256; ++b) sum += h[b], mean += h[b] * b;
  mean /= sum;
  for (int b = 0; b < 256; ++b) var += h[b] * (b - mean) * (b - mean);
  var /= sum;
  EXPECT_NEAR(sum, 1.0, 1e-9);
  EXPECT_NEAR((mean - 60) * 8.0, 80.0, 8.0);                               // EMG mean = tau
  EXPECT_NEAR(std::sqrt(var) * 8.0, std::sqrt(30.0 * 30 + 80 * 80), 8.0);  // sqrt(sigma^2 + tau^2)
}

TEST(SensorSimulation, RejectsMismatchedPerPointParameters) {
  Capture c = Flat(2, 8, 1.0f);
  SensorModel m;
  m.gain = {1.0, 2.0};  // 4 measurements
  EXPECT_FALSE(SimulateSensor(m, {}, &c).ok());
}

}  // namespace
}  // namespace umbra::sim
