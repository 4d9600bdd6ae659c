#include <gtest/gtest.h>

#include <cmath>

#include "core/units.h"
#include "sim/photon_sampler.h"
#include "sim/sensor_response.h"

namespace umbra::sim {
namespace {

const TimeAxis kAxis{32, PicosecondsToSeconds(100.0), 0.0, false};

std::vector<double> Histogram(const std::vector<PhotonEvent>& events, bool afterpulses_too = true) {
  std::vector<double> h(kAxis.bins, 0.0);
  for (const auto& e : events) {
    if (!afterpulses_too && e.afterpulse) continue;
    const int b = static_cast<int>(std::floor(e.time_ps / 100.0));
    if (b >= 0 && b < kAxis.bins) h[b] += 1;
  }
  return h;
}

TEST(PhotonSampler, LowFluxCountsFollowTheExpectation) {
  SensorModel m = SensorModel::Ideal();
  std::vector<double> expected(32, 0.0);
  expected[10] = 0.01;
  expected[20] = 0.03;
  auto s = PhotonSampler::Create(expected, kAxis, m, 0, {});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  std::vector<PhotonEvent> ev;
  s->Next(400000, &ev);
  const auto h = Histogram(ev);
  const double n = 400000;
  EXPECT_NEAR(h[10], n * (1 - std::exp(-0.01)), 5 * std::sqrt(n * 0.01));
  EXPECT_NEAR(h[20], n * (1 - std::exp(-0.03)), 5 * std::sqrt(n * 0.03));
  for (const auto& e : ev) {
    EXPECT_EQ(e.channel, 1);
    EXPECT_GE(e.time_ps, 0.0);
    EXPECT_LT(e.time_ps, s->period_ps());
  }
  EXPECT_EQ(s->stats().pulses, 400000);
}

TEST(PhotonSampler, DeadTimePileUpMatchesCoates) {
  SensorModel m = SensorModel::Ideal();
  m.dead_time_ns = 20;                     // longer than the 3.2 ns window, shorter than the 100 ns period
  std::vector<double> expected(32, 0.04);  // 1.28 photons per pulse: strong pile-up
  auto s = PhotonSampler::Create(expected, kAxis, m, 0, {});
  ASSERT_TRUE(s.ok());
  std::vector<PhotonEvent> ev;
  const double n = 200000;
  s->Next(static_cast<std::int64_t>(n), &ev);
  const auto h = Histogram(ev);
  const auto p = CoatesDetectionProbability(expected, 1000);
  for (int b = 0; b < 32; ++b) EXPECT_NEAR(h[b], n * p[b], 5 * std::sqrt(n * p[b])) << "bin " << b;
  EXPECT_GT(h[0], 2.5 * h[31]);  // the distortion is real
  EXPECT_GT(s->stats().lost_to_dead_time, 0);
}

// For `per_pulse` photons per pulse in each bin of `axis`: the expected counts of one measurement
// (ExpectedCounts, no IRF) and the histogram of the photon sampler's detections over the same exposure.
struct ExpectedAndSampled {
  std::vector<double> expected, sampled;
  double pulses = 0;
};

ExpectedAndSampled ExpectAndSample(const SensorModel& m, const TimeAxis& axis,
                                   const std::vector<double>& per_pulse, std::uint64_t seed) {
  ExpectedAndSampled r;
  r.pulses = m.laser_repetition_rate_hz * m.exposure_s;
  std::vector<float> intensity(per_pulse.size());
  for (size_t b = 0; b < per_pulse.size(); ++b) intensity[b] = static_cast<float>(per_pulse[b] * r.pulses);
  r.expected.resize(per_pulse.size());
  ExpectedCounts(m, axis, 0, intensity, /*convolve_irf=*/false, r.expected);
  PhotonSamplerOptions o;
  o.apply_irf = false;
  o.seed = seed;
  auto s = PhotonSampler::Create(per_pulse, axis, m, 0, o);
  EXPECT_TRUE(s.ok()) << s.status().message();
  r.sampled.assign(per_pulse.size(), 0.0);
  if (!s.ok()) return r;
  std::vector<PhotonEvent> ev;
  s->Next(static_cast<std::int64_t>(r.pulses), &ev);
  const double start_ps = SecondsToPicoseconds(axis.start_s),
               width_ps = SecondsToPicoseconds(axis.bin_width_s);
  for (const PhotonEvent& e : ev) {
    const int b = static_cast<int>(std::floor((e.time_ps - start_ps) / width_ps));
    if (b >= 0 && b < axis.bins) r.sampled[static_cast<size_t>(b)] += 1;
  }
  return r;
}

double Sum(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s;
}

// A dead time longer than the laser period (30 ns at 40 MHz): a detection late in one pulse blocks the
// start of the next. The expected counts of SimulateSensor (StationaryDetectionProbability) match the
// photon-by-photon sampler, which models the detector in absolute time; in-pulse Coates does not.
TEST(PhotonSampler, ExpectedCountsMatchTheSamplerWhenDeadTimeSpansPulses) {
  SensorModel m = SensorModel::Ideal();
  m.laser_repetition_rate_hz = 40e6;  // 25 ns period
  m.dead_time_ns = 30;
  m.exposure_s = 0.05;                                                                        // 2e6 pulses
  const TimeAxis axis{400, PicosecondsToSeconds(50.0), PicosecondsToSeconds(2000.0), false};  // 2-22 ns
  std::vector<double> per_pulse(400, 2e-4);                                                   // background
  for (int b = 0; b < 400; ++b) per_pulse[b] += 0.25 * std::exp(-0.5 * std::pow((b - 150) / 10.0, 2)) / 25.0;
  const ExpectedAndSampled r = ExpectAndSample(m, axis, per_pulse, 5);
  const double sampled = Sum(r.sampled), stationary = Sum(r.expected);
  const double in_pulse = Sum(CoatesDetectionProbability(per_pulse, 600)) * r.pulses;
  EXPECT_NEAR(stationary / sampled, 1.0, 0.01) << sampled << " " << stationary;
  EXPECT_GT(in_pulse / sampled, 1.05) << "the spill into the next pulse must matter in this set-up";
  // Bin by bin around the peak, within the sampling noise.
  for (int b = 120; b < 180; ++b)
    EXPECT_NEAR(r.sampled[b], r.expected[b], 5 * std::sqrt(r.expected[b]) + 5) << b;
}

// A dead time much shorter than the window (2 ns in a 20 ns window): several detections per pulse. The
// detector is non-paralysable (photons while it is dead do not extend the dead time), as the sampler models
// it; the expected counts follow it, where Coates' exp(-sum lambda) (the paralysable detector) says fewer.
TEST(PhotonSampler, ExpectedCountsMatchTheSamplerForAShortDeadTime) {
  SensorModel m = SensorModel::Ideal();
  m.dead_time_ns = 2;
  m.exposure_s = 0.02;                                               // 2e5 pulses at 10 MHz
  const TimeAxis axis{400, PicosecondsToSeconds(50.0), 0.0, false};  // 0-20 ns
  const std::vector<double> per_pulse(400, 0.01);                    // 4 photons per pulse
  const ExpectedAndSampled r = ExpectAndSample(m, axis, per_pulse, 9);
  const double sampled = Sum(r.sampled), stationary = Sum(r.expected);
  const double paralysable = Sum(CoatesDetectionProbability(per_pulse, 40)) * r.pulses;
  EXPECT_NEAR(stationary / sampled, 1.0, 0.01) << sampled << " " << stationary;
  EXPECT_LT(paralysable / sampled, 0.98) << paralysable << " " << sampled;
}

// Ambient background arrives all round the laser period, as dark counts do: in a 2 ns window of a 100 ns
// period, the background outside the window leaves a 40 ns dead time dead at the window's start in about 4 %
// of the pulses. The sampler and the stationary model (ExpectedCounts) agree on it.
TEST(PhotonSampler, BackgroundOutsideAShortWindowCausesDeadTimeAsInTheStationaryModel) {
  SensorModel m = SensorModel::Ideal();
  m.dead_time_ns = 40;
  m.exposure_s = 1.0;                                                                         // 1e7 pulses
  const TimeAxis axis{40, PicosecondsToSeconds(50.0), PicosecondsToSeconds(10000.0), false};  // 10-12 ns
  const double pulses = m.laser_repetition_rate_hz * m.exposure_s;
  m.background_counts_per_bin = 5e-5 * pulses;  // 0.1 photons per period, 0.002 in the window
  std::vector<double> per_pulse(40, 0.0);
  for (int b = 0; b < 40; ++b) per_pulse[b] = 0.01 * std::exp(-0.5 * std::pow((b - 20) / 3.0, 2)) / 7.52;
  const ExpectedAndSampled r = ExpectAndSample(m, axis, per_pulse, 21);
  const double sampled = Sum(r.sampled), stationary = Sum(r.expected);
  double photons = 0;  // what a detector without dead time would count in the window
  for (int b = 0; b < 40; ++b) photons += (per_pulse[b] + 5e-5) * pulses;
  EXPECT_NEAR(stationary / sampled, 1.0, 3 / std::sqrt(sampled)) << sampled << " " << stationary;
  EXPECT_LT(sampled / photons, 0.97) << "the outside background must make the detector dead in the window";
  EXPECT_GT(sampled / photons, 0.94);
}

// Afterpulses are lost in a later detection's dead time as photons are, in the stationary model as in the
// sampler: a strong peak (0.5 photons per pulse), afterpulsing 30 % with a 20 ns tail and a 60 ns dead time
// in a 100 ns period, so that many afterpulses fire while the detector is dead. The sampler's histogram over
// the whole period is ExpectedCounts' within its Poisson noise; afterpulses added to the piled-up photons
// unblocked (as ExpectedCounts did) are far off.
TEST(PhotonSampler, ExpectedCountsMatchTheSamplerWithStrongAfterpulsingAndALongDeadTime) {
  SensorModel m = SensorModel::Ideal();
  m.dead_time_ns = 60;
  m.afterpulsing_probability = 0.3;
  m.afterpulsing_tau_ns = 20;
  m.exposure_s = 0.1;                                                 // 1e6 pulses at 10 MHz
  const TimeAxis axis{400, PicosecondsToSeconds(250.0), 0.0, false};  // the whole period
  std::vector<double> per_pulse(400, 1e-4);
  for (int b = 0; b < 400; ++b) per_pulse[b] += 0.5 * std::exp(-0.5 * std::pow((b - 40) / 2.0, 2)) / 5.013;
  const ExpectedAndSampled r = ExpectAndSample(m, axis, per_pulse, 31);
  double chi2 = 0;
  for (int b = 0; b < 400; ++b) chi2 += std::pow(r.sampled[b] - r.expected[b], 2) / r.expected[b];
  EXPECT_LT(chi2 / 400, 1.25) << "sampled " << Sum(r.sampled) << ", expected " << Sum(r.expected);
  EXPECT_NEAR(Sum(r.expected) / Sum(r.sampled), 1.0, 3 / std::sqrt(Sum(r.sampled)));
  std::vector<double> unblocked(400);
  for (int b = 0; b < 400; ++b) unblocked[b] = per_pulse[b] * r.pulses;
  ApplyPileUp(m, axis, unblocked);
  const std::vector<double> after = Afterpulses(unblocked, 0.3, 80.0, 240, 400, 0);
  for (int b = 0; b < 400; ++b) unblocked[b] += after[b];
  RecordProperty("reduced_chi2", std::to_string(chi2 / 400));
  RecordProperty("expected_over_sampled", std::to_string(Sum(r.expected) / Sum(r.sampled)));
  RecordProperty("unblocked_over_sampled", std::to_string(Sum(unblocked) / Sum(r.sampled)));
  EXPECT_GT(Sum(unblocked) / Sum(r.sampled), 1.03) << "the blocking of afterpulses must matter here";
}

TEST(PhotonSampler, DeadTimeCarriesAcrossPulses) {
  SensorModel m = SensorModel::Ideal();
  m.laser_repetition_rate_hz = 1e9;  // 1 ns period, a 3.2 ns window would not fit: use 8 bins
  m.dead_time_ns = 1.5;
  const TimeAxis axis{8, PicosecondsToSeconds(100.0), 0.0, false};
  std::vector<double> expected(8, 0.2);
  auto s = PhotonSampler::Create(expected, axis, m, 0, {});
  ASSERT_TRUE(s.ok());
  std::vector<PhotonEvent> ev;
  s->Next(100000, &ev);
  for (size_t i = 1; i < ev.size(); ++i) {
    const double dt = (ev[i].pulse - ev[i - 1].pulse) * 1000.0 + ev[i].time_ps - ev[i - 1].time_ps;
    ASSERT_GE(dt, 1500.0 - 1e-6);
  }
}

TEST(PhotonSampler, AfterpulsingRateAndDelay) {
  SensorModel m = SensorModel::Ideal();
  m.afterpulsing_probability = 0.05;
  m.afterpulsing_tau_ns = 30;
  m.dead_time_ns = 10;
  std::vector<double> expected(32, 0.0);
  expected[3] = 0.02;
  auto s = PhotonSampler::Create(expected, kAxis, m, 0, {});
  ASSERT_TRUE(s.ok());
  std::vector<PhotonEvent> ev;
  s->Next(2000000, &ev);
  const PhotonSamplerStats& st = s->stats();
  const double frac = double(st.afterpulses) / st.detections;
  EXPECT_NEAR(frac, 0.05, 5 * std::sqrt(0.05 / st.detections));
  // Mean delay of an afterpulse after its parent: dead time + tau (when nothing intervenes, almost always).
  double delay = 0;
  int count = 0;
  for (size_t i = 1; i < ev.size(); ++i)
    if (ev[i].afterpulse && !ev[i - 1].afterpulse) {
      delay += (ev[i].pulse - ev[i - 1].pulse) * s->period_ps() + ev[i].time_ps - ev[i - 1].time_ps;
      ++count;
    }
  ASSERT_GT(count, 500);
  EXPECT_NEAR(delay / count, 40000.0, 5 * 30000.0 / std::sqrt(count));
}

TEST(PhotonSampler, DarkCountsAreUniformOverThePeriod) {
  SensorModel m = SensorModel::Ideal();
  m.dark_count_rate_hz = 2e5;  // 0.02 per 100 ns period
  std::vector<double> expected(32, 0.0);
  auto s = PhotonSampler::Create(expected, kAxis, m, 0, {});
  ASSERT_TRUE(s.ok());
  std::vector<PhotonEvent> ev;
  const double n = 1e6;
  s->Next(static_cast<std::int64_t>(n), &ev);
  EXPECT_NEAR(double(ev.size()), n * (1 - std::exp(-0.02)), 5 * std::sqrt(n * 0.02));
  int first_half = 0;
  for (const auto& e : ev) first_half += e.time_ps < 50000.0;
  EXPECT_NEAR(first_half, ev.size() / 2.0, 5 * std::sqrt(ev.size() / 4.0));
  EXPECT_EQ(s->stats().dark, static_cast<std::int64_t>(ev.size()));
}

TEST(PhotonSampler, EventsDoNotDependOnHowPulsesAreBatched) {
  SensorModel m;
  m.afterpulsing_probability = 0.1;
  m.dead_time_ns = 30;
  m.dark_count_rate_hz = 1e4;
  std::vector<double> expected(32, 0.003);
  PhotonSamplerOptions o;
  o.seed = 99;
  auto a = PhotonSampler::Create(expected, kAxis, m, 4, o);
  auto b = PhotonSampler::Create(expected, kAxis, m, 4, o);
  ASSERT_TRUE(a.ok() && b.ok());
  std::vector<PhotonEvent> ea, eb;
  a->Next(300000, &ea);
  for (int i = 0; i < 300; ++i) b->Next(1000, &eb);
  ASSERT_EQ(ea.size(), eb.size());
  for (size_t i = 0; i < ea.size(); ++i) {
    EXPECT_EQ(ea[i].pulse, eb[i].pulse);
    EXPECT_EQ(ea[i].time_ps, eb[i].time_ps);
  }
}

TEST(Rng, ZigguratExponentialHasTheRightMomentsAndTail) {
  Rng rng(17);
  const int n = 400000;
  double mean = 0, m2 = 0;
  int tail = 0;
  for (int i = 0; i < n; ++i) {
    const double e = rng.StandardExponential();
    ASSERT_GE(e, 0.0);
    mean += e;
    m2 += e * e;
    tail += e > 3.0;
  }
  mean /= n;
  m2 /= n;
  EXPECT_NEAR(mean, 1.0, 5 * std::sqrt(1.0 / n));
  EXPECT_NEAR(m2 - mean * mean, 1.0, 5 * std::sqrt(8.0 / n));
  EXPECT_NEAR(tail, n * std::exp(-3.0), 5 * std::sqrt(n * std::exp(-3.0)));
}

TEST(PhotonSampler, RejectsAWindowLongerThanThePeriod) {
  SensorModel m;
  m.laser_repetition_rate_hz = 1e9;
  std::vector<double> expected(32, 0.0);
  EXPECT_FALSE(PhotonSampler::Create(expected, kAxis, m, 0, {}).ok());
}

}  // namespace
}  // namespace umbra::sim
