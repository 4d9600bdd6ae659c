// Each method's own operator (the LCT resampling operator, the fbp Laplacian filter, the phasor wavelet)
// and the method factory.
#include <gtest/gtest.h>

#include <cmath>

#include "recon/internal/backprojection.h"
#include "recon/internal/lct.h"
#include "recon/internal/phasor.h"
#include "recon/method.h"

namespace umbra::recon {
namespace {

TEST(Lct, ResamplingOperatorMatchesThePaper) {
  const int m = 64;
  const SparseRows op = LctResamplingOperator(m);
  ASSERT_EQ(op.rows(), m);
  // Row i averages the t-samples with t^2 in v-bin i, weighted by 1/sqrt(x): each row's weights sum to the
  // mean of 1/sqrt(x) over its fine samples, and columns increase with rows (t = sqrt(v)).
  int last_col = 0;
  for (int i = 0; i < m; ++i) {
    double sum = 0, expect = 0;
    for (int k = op.row_start[i]; k < op.row_start[i + 1]; ++k) {
      sum += op.weight[k];
      EXPECT_GE(op.col[k], last_col - 1);
    }
    for (long x = static_cast<long>(i) * m + 1; x <= static_cast<long>(i + 1) * m; ++x)
      expect += 1.0 / std::sqrt(x) / m;
    EXPECT_NEAR(sum, expect, 1e-5);
    last_col = op.col[op.row_start[i]];
    // v-bin i holds t in [sqrt(i/m), sqrt((i+1)/m)): first column = floor(sqrt(i m)).
    EXPECT_EQ(op.col[op.row_start[i]],
              std::min(m - 1, static_cast<int>(std::ceil(std::sqrt(i * m + 1.0))) - 1));
  }
}

TEST(Backprojection, LaplacianFilterPeaksOnAStepEdgeBump) {
  Volume v = Volume::Zeros(Bounds{0, 1, 0, 1, 0, 1}, 1, 1, 32);
  for (int iz = 0; iz < 32; ++iz)
    v.at(0, 0, iz) = static_cast<float>(std::exp(-0.5 * (iz - 12) * (iz - 12) / 9.0));
  FilterLaplacianZ(&v, 1.0, 1);
  int best = 0;
  for (int iz = 0; iz < 32; ++iz) {
    EXPECT_GE(v.at(0, 0, iz), 0.0f);
    if (v.at(0, 0, iz) > v.at(0, 0, best)) best = iz;
  }
  EXPECT_EQ(best, 12);
  EXPECT_FLOAT_EQ(v.at(0, 0, 20), 0.0f);  // the blurred flanks (positive curvature) are removed
}

TEST(Phasor, FilterIsAComplexWaveletAtThePeak) {
  std::vector<float> h(256, 0.0f);
  h[100] = 1.0f;
  PhasorPulse pulse;
  pulse.wavelength_m = 0.04;
  pulse.sigma_m = 4 * 0.04 / 6;
  const auto p = PhasorFilter(h.data(), 256, 0.004, pulse);
  int best = 0;
  for (int i = 0; i < 256; ++i)
    if (std::abs(p[i]) > std::abs(p[best])) best = i;
  EXPECT_EQ(best, 100);
  // Phase advances by 2 pi per wavelength (10 bins of 4 mm) away from the peak.
  const double dphi = std::arg(p[105] / p[100]);
  EXPECT_NEAR(std::abs(dphi), kPi, 0.05);
  EXPECT_LT(std::abs(p[150]), 1e-3 * std::abs(p[100]));
}

TEST(Methods, FactoryListsTheMethodsAndRejectsOthers) {
  for (const std::string& n : MethodNames()) {
    auto m = MakeMethod(n);
    ASSERT_TRUE(m.ok()) << n;
    EXPECT_EQ((*m)->name(), n);
  }
  auto bad = MakeMethod("nope");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("bp, fbp, lct, fk, phasor"), std::string::npos);
  ReconOptions o;
  o.downsample = 0;
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace umbra::recon
