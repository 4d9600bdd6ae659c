#include "calibration/irf_fit.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace umbra::calibration {
namespace {

// A Poisson-sampled histogram of a known EMG on a background.
void MakeHistogram(const Irf& truth, double total, double background, double step, std::vector<double>* t,
                   std::vector<double>* c, unsigned seed) {
  std::mt19937_64 rng(seed);
  for (double x = -200; x < 600; x += step) {
    const double mean = IrfModelCounts(truth, x, step, total, background);
    t->push_back(x);
    c->push_back(static_cast<double>(std::poisson_distribution<long>(mean)(rng)));
  }
}

TEST(IrfFit, RecoversEmgParametersWithinUncertainty) {
  Irf truth;
  truth.model = IrfModel::kEmg;
  truth.sigma_ps = 15;
  truth.tau_ps = 40;
  truth.offset_ps = 20;
  std::vector<double> t, c;
  MakeHistogram(truth, 2e5, 3.0, 1.0, &t, &c, 7);
  auto fit = FitIrf(t, c);
  ASSERT_TRUE(fit.ok()) << fit.status().message();
  EXPECT_TRUE(fit->converged) << fit->BriefReport();
  EXPECT_NEAR(fit->irf.sigma_ps, 15, 4 * fit->uncertainty.sigma_ps + 0.1) << fit->BriefReport();
  EXPECT_NEAR(fit->irf.tau_ps, 40, 4 * fit->uncertainty.tau_ps + 0.1) << fit->BriefReport();
  EXPECT_NEAR(fit->irf.offset_ps, 20, 4 * fit->uncertainty.offset_ps + 0.1) << fit->BriefReport();
  EXPECT_LT(fit->uncertainty.sigma_ps, 1.0);
  EXPECT_NEAR(fit->reduced_chi2, 1.0, 0.2);
  EXPECT_NEAR(fit->background, 3.0, 0.3);
}

TEST(IrfFit, GaussianFitOfAGaussian) {
  Irf truth;
  truth.sigma_ps = 25;
  truth.offset_ps = 100;
  std::vector<double> t, c;
  MakeHistogram(truth, 5e4, 0.0, 2.0, &t, &c, 3);
  IrfFitOptions options;
  options.model = IrfModel::kGaussian;
  auto fit = FitIrf(t, c, options);
  ASSERT_TRUE(fit.ok());
  EXPECT_NEAR(fit->irf.sigma_ps, 25, 0.5);
  EXPECT_NEAR(fit->irf.offset_ps, 100, 0.5);
  EXPECT_DOUBLE_EQ(fit->irf.tau_ps, 0.0);
}

TEST(IrfFit, EmptyOrMismatchedInputIsAnError) {
  std::vector<double> t(20), c(20, 0.0);
  for (int i = 0; i < 20; ++i) t[i] = i;
  EXPECT_FALSE(FitIrf(t, c).ok());
  std::vector<double> shorter(10, 1.0);
  EXPECT_FALSE(FitIrf(t, shorter).ok());
}

}  // namespace
}  // namespace umbra::calibration
