// The IRF estimator on direct-return histograms the photon sampler made photon by photon (a point on the
// wall at a known time, the detector's jitter, dark counts, dead time) with known truth.
#include "calibration/irf_fit.h"

#include <gtest/gtest.h>

#include <vector>

#include "sim/photon_sampler.h"

namespace umbra::calibration {
namespace {

struct Recording {
  std::vector<double> t, counts;
  double true_centre_ps = 0;  // where the IRF's offset puts the response in these times
};

// 10 MHz, `signal` photons per pulse returning at bin 100 of 4 ps bins, dark counts, 40 ns dead time.
Recording DirectReturn(const Irf& irf, double signal, std::int64_t pulses, std::uint64_t seed) {
  SensorModel m = SensorModel::Ideal();
  m.irf = irf;
  m.dead_time_ns = 40.0;
  m.dark_count_rate_hz = 5e4;
  m.exposure_s = pulses / m.laser_repetition_rate_hz;
  TimeAxis time;
  time.bins = 400;
  time.bin_width_s = 4e-12;
  time.start_s = 2e-9;
  std::vector<double> per_pulse(time.bins, 0.0);
  per_pulse[100] = signal;
  sim::PhotonSamplerOptions options;
  options.seed = seed;
  auto h = sim::SampleHistogram(per_pulse, time, m, pulses, options);
  EXPECT_TRUE(h.ok()) << h.status().message();
  Recording r;
  r.counts = *h;
  for (int k = 0; k < time.bins; ++k) r.t.push_back(2000.0 + (k + 0.5) * 4.0);
  r.true_centre_ps = 2000.0 + 100.5 * 4.0 + irf.offset_ps;
  return r;
}

Irf Emg(double sigma, double tau, double offset) {
  Irf irf;
  irf.model = IrfModel::kEmg;
  irf.sigma_ps = sigma;
  irf.tau_ps = tau;
  irf.offset_ps = offset;
  return irf;
}

TEST(IrfFit, RecoversEmgParametersWithinUncertainty) {
  const Irf truth = Emg(20, 40, 15);
  const Recording r = DirectReturn(truth, 0.01, 5'000'000, 7);
  auto fit = FitIrf(r.t, r.counts);
  ASSERT_TRUE(fit.ok()) << fit.status().message();
  EXPECT_TRUE(fit->converged) << fit->BriefReport();
  EXPECT_NEAR(fit->irf.sigma_ps, 20, 4 * fit->uncertainty.sigma_ps) << fit->BriefReport();
  EXPECT_NEAR(fit->irf.tau_ps, 40, 4 * fit->uncertainty.tau_ps) << fit->BriefReport();
  EXPECT_NEAR(fit->irf.offset_ps, r.true_centre_ps, 4 * fit->uncertainty.offset_ps) << fit->BriefReport();
  EXPECT_NEAR(fit->fwhm_ps, truth.fwhm_ps(), 4 * fit->fwhm_sigma_ps) << fit->BriefReport();
  EXPECT_LT(std::abs(fit->fwhm_ps / truth.fwhm_ps() - 1), 0.03) << fit->BriefReport();
  EXPECT_LT(fit->uncertainty.sigma_ps, 1.0);
  EXPECT_NEAR(fit->reduced_chi2, 1.0, 0.25);
}

TEST(IrfFit, TwoEmgsRecoverTheSlowTail) {
  Irf truth = Emg(15, 25, 0);
  truth.model = IrfModel::kEmg2;
  truth.tau2_ps = 150;
  truth.tail2_fraction = 0.2;
  const Recording r = DirectReturn(truth, 0.01, 10'000'000, 17);
  IrfFitOptions options;
  options.model = IrfModel::kEmg2;
  auto fit = FitIrf(r.t, r.counts, options);
  ASSERT_TRUE(fit.ok()) << fit.status().message();
  EXPECT_NEAR(fit->irf.tau2_ps, 150, 4 * fit->uncertainty.tau2_ps) << fit->BriefReport();
  EXPECT_NEAR(fit->irf.tail2_fraction, 0.2, 4 * fit->uncertainty.tail2_fraction) << fit->BriefReport();
  EXPECT_NEAR(fit->irf.tau_ps, 25, 4 * fit->uncertainty.tau_ps) << fit->BriefReport();
  EXPECT_LT(std::abs(fit->fwhm_ps / truth.fwhm_ps() - 1), 0.03) << fit->BriefReport();
  EXPECT_NEAR(fit->reduced_chi2, 1.0, 0.25);
  // One tail cannot follow it.
  auto one = FitIrf(r.t, r.counts);
  ASSERT_TRUE(one.ok());
  EXPECT_GT(one->reduced_chi2, fit->reduced_chi2 + 0.5) << one->BriefReport();
}

TEST(IrfFit, GaussianFitOfAGaussian) {
  Irf truth;
  truth.sigma_ps = 25;
  truth.offset_ps = -10;
  const Recording r = DirectReturn(truth, 0.01, 2'000'000, 3);
  IrfFitOptions options;
  options.model = IrfModel::kGaussian;
  auto fit = FitIrf(r.t, r.counts, options);
  ASSERT_TRUE(fit.ok());
  EXPECT_NEAR(fit->irf.sigma_ps, 25, 4 * fit->uncertainty.sigma_ps) << fit->BriefReport();
  EXPECT_NEAR(fit->irf.offset_ps, r.true_centre_ps, 4 * fit->uncertainty.offset_ps) << fit->BriefReport();
  EXPECT_DOUBLE_EQ(fit->irf.tau_ps, 0.0);
}

TEST(IrfFit, TableHasTheFwhmOfTheResponse) {
  const Irf truth = Emg(20, 40, 0);
  const Recording r = DirectReturn(truth, 0.01, 5'000'000, 9);
  IrfFitOptions options;
  options.model = IrfModel::kTable;
  auto fit = FitIrf(r.t, r.counts, options);
  ASSERT_TRUE(fit.ok());
  EXPECT_EQ(fit->irf.model, IrfModel::kTable);
  EXPECT_TRUE(fit->irf.Validate().ok());
  // The binned response's FWHM: within its counting noise and half a bin (the table's resolution).
  EXPECT_NEAR(fit->fwhm_ps, truth.fwhm_ps(), 4 * fit->fwhm_sigma_ps + 2.0) << fit->BriefReport();
}

TEST(IrfFit, TheTablesFwhmSigmaIsTheScatterOverSeeds) {
  // The count-based sigma against the spread of the FWHM over recordings of the same response: two narrow
  // responses (7 and 3 bins FWHM), 4e4 counts each.
  for (const Irf& truth : {Emg(10, 10, 0), Emg(4, 3, 0)}) {
    std::vector<double> fwhm;
    double sigma = 0.0;
    constexpr int kSeeds = 32;
    for (int seed = 0; seed < kSeeds; ++seed) {
      const Recording r = DirectReturn(truth, 0.01, 400'000, 100 + seed);
      IrfFitOptions options;
      options.model = IrfModel::kTable;
      auto fit = FitIrf(r.t, r.counts, options);
      ASSERT_TRUE(fit.ok()) << fit.status().message();
      fwhm.push_back(fit->fwhm_ps);
      sigma += fit->fwhm_sigma_ps / kSeeds;
    }
    double mean = 0.0, scatter = 0.0;
    for (double f : fwhm) mean += f / kSeeds;
    for (double f : fwhm) scatter += (f - mean) * (f - mean) / (kSeeds - 1);
    scatter = std::sqrt(scatter);
    // 32 seeds estimate the scatter to about 13 % (measured: 0.89 and 1.02 of the mean sigma, 1.48 and 0.36
    // ps; the rounding sigma of the old whole-bin FWHM was 1.63 ps for both).
    EXPECT_GT(scatter, 0.7 * sigma) << "fwhm " << mean << " scatter " << scatter << " sigma " << sigma;
    EXPECT_LT(scatter, 1.4 * sigma) << "fwhm " << mean << " scatter " << scatter << " sigma " << sigma;
  }
}

TEST(IrfFit, FixedShapeFindsTheTimeZero) {
  const Irf truth = Emg(20, 40, 33);
  const Recording r = DirectReturn(truth, 0.01, 200'000, 4);
  IrfFitOptions options;
  options.fix_shape = true;
  options.shape = truth;
  auto fit = FitIrf(r.t, r.counts, options);
  ASSERT_TRUE(fit.ok()) << fit.status().message();
  EXPECT_NEAR(fit->irf.offset_ps, r.true_centre_ps, 4 * fit->uncertainty.offset_ps) << fit->BriefReport();
  EXPECT_LT(std::abs(fit->irf.offset_ps - r.true_centre_ps), 1.0) << "a quarter of a 4 ps bin";
  EXPECT_DOUBLE_EQ(fit->irf.sigma_ps, 20);
}

TEST(IrfFit, TooFewCountsOrMismatchedInputIsAnError) {
  std::vector<double> t(20), c(20, 0.0);
  for (int i = 0; i < 20; ++i) t[i] = i;
  auto fit = FitIrf(t, c);
  ASSERT_FALSE(fit.ok());
  EXPECT_NE(fit.status().message().find("too few counts"), std::string::npos) << fit.status().message();
  std::vector<double> shorter(10, 1.0);
  EXPECT_FALSE(FitIrf(t, shorter).ok());
}

}  // namespace
}  // namespace umbra::calibration
