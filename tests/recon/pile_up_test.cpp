// Reconstruction's pile-up correction against the photon-by-photon simulator: histograms of the detections
// the PhotonSampler makes (dead time carried across pulses), corrected by CoatesCorrect, give back the
// photons that reached the detector, within Poisson noise, for dead times shorter and longer than a period.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/units.h"
#include "recon/preprocess.h"
#include "sim/photon_sampler.h"

namespace umbra::recon {
namespace {

struct RoundTrip {
  std::vector<double> photons;  // expected photons per bin over the exposure (truth)
  std::vector<float> detected;  // histogram of the sampled detections
  SensorModel model;
  TimeAxis time;
};

// A peak of `peak_per_pulse` photons per pulse on a flat background, over a window that is the whole 100 ns
// period (so the sampler's background and the model's fill the same bins).
RoundTrip Simulate(double dead_time_ns, double peak_per_pulse, std::int64_t pulses) {
  RoundTrip r;
  r.time.bins = 1000;
  r.time.bin_width_s = 100e-12;
  r.time.start_s = 0.0;
  r.model = SensorModel::Ideal();
  r.model.laser_repetition_rate_hz = 10e6;
  r.model.exposure_s = static_cast<double>(pulses) / r.model.laser_repetition_rate_hz;
  r.model.dead_time_ns = dead_time_ns;
  r.model.dark_count_rate_hz = 2e4;
  const double background_per_pulse = 2e-4;  // per bin
  r.model.background_counts_per_bin = background_per_pulse * static_cast<double>(pulses);
  std::vector<double> per_pulse(r.time.bins, 0.0);
  for (int b = 0; b < r.time.bins; ++b) {
    const double x = (b - 300) / 8.0;
    per_pulse[b] = peak_per_pulse * std::exp(-0.5 * x * x) / (8.0 * std::sqrt(2.0 * M_PI));
  }
  sim::PhotonSamplerOptions options;
  options.seed = 11;
  options.apply_irf = false;
  auto sampler = sim::PhotonSampler::Create(per_pulse, r.time, r.model, 0, options);
  EXPECT_TRUE(sampler.ok()) << sampler.status().message();
  std::vector<sim::PhotonEvent> events;
  sampler->Next(pulses, &events);
  r.detected.assign(r.time.bins, 0.0f);
  for (const sim::PhotonEvent& e : events) r.detected[static_cast<int>(e.time_ps / 100.0)] += 1.0f;
  const double dark = r.model.DarkCountsPerBin(r.time.bin_width_s);
  r.photons.resize(r.time.bins);
  for (int b = 0; b < r.time.bins; ++b)
    r.photons[b] = per_pulse[b] * static_cast<double>(pulses) + r.model.background_counts_per_bin + dark;
  return r;
}

// Pearson chi^2 per bin of `h` against `expected` (Poisson variance of the photons, scaled by the
// detected / expected ratio of the correction's gain).
double ChiSquarePerBin(const std::vector<float>& h, const std::vector<double>& expected) {
  double chi2 = 0.0;
  for (size_t b = 0; b < h.size(); ++b) chi2 += (h[b] - expected[b]) * (h[b] - expected[b]) / expected[b];
  return chi2 / static_cast<double>(h.size());
}

void ExpectRoundTrip(double dead_time_ns) {
  RoundTrip r = Simulate(dead_time_ns, /*peak_per_pulse=*/0.2, /*pulses=*/2'000'000);
  // Uncorrected, the detections fall clearly short of the photons at the peak.
  double peak_photons = 0.0, peak_detected = 0.0;
  for (int b = 280; b < 320; ++b) {
    peak_photons += r.photons[b];
    peak_detected += r.detected[b];
  }
  EXPECT_LT(peak_detected, 0.95 * peak_photons) << "dead time " << dead_time_ns << " ns piles up too little";
  CoatesCorrect(r.model, r.time, r.detected.data());
  double corrected_peak = 0.0, corrected_total = 0.0, photons_total = 0.0;
  for (int b = 0; b < r.time.bins; ++b) {
    corrected_total += r.detected[b];
    photons_total += r.photons[b];
    if (b >= 280 && b < 320) corrected_peak += r.detected[b];
  }
  EXPECT_NEAR(corrected_peak / peak_photons, 1.0, 4.0 / std::sqrt(peak_detected)) << dead_time_ns;
  EXPECT_NEAR(corrected_total / photons_total, 1.0, 0.01) << dead_time_ns;
  // Bin by bin: Poisson scatter, inflated by the correction (about 1 / live fraction); a bias of the
  // uncorrected size (tens of counts per bin) would give chi^2 in the hundreds.
  EXPECT_LT(ChiSquarePerBin(r.detected, r.photons), 3.0) << dead_time_ns;
}

TEST(PileUpCorrection, InvertsTheSamplersPileUpForAShortDeadTime) { ExpectRoundTrip(3.0); }

TEST(PileUpCorrection, InvertsTheSamplersPileUpForADeadTimeLongerThanThePeriod) { ExpectRoundTrip(150.0); }

TEST(PileUpCorrection, NoDeadTimeLeavesTheHistogramAlone) {
  RoundTrip r = Simulate(0.0, 0.2, 1000);
  const std::vector<float> before = r.detected;
  CoatesCorrect(r.model, r.time, r.detected.data());
  EXPECT_EQ(before, r.detected);
}

}  // namespace
}  // namespace umbra::recon
