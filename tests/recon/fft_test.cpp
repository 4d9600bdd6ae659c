// recon/fft.h: FFTW plans are reused across calls of equal size; the padded transform equals the full one.
#include "recon/internal/fft.h"

#include <gtest/gtest.h>

#include <cmath>

#include "recon/method.h"

namespace umbra::recon {
namespace {

TEST(Fft, PlansAreReusedAcrossCallsOfEqualSize) {
  // A point at depth 0.3 m below grid point (4, 4) in a 8x8 confocal scan: path 2 sqrt(rho^2 + z^2).
  const double z = 0.3, bin = 0.006;
  Capture c =
      Capture::Zeros(ScanGeometry::ConfocalGrid({8, 8}, 0.4), TimeAxis::FromPath(128, bin, 0.0, false));
  const Eigen::Vector3d x(c.geometry.laser_points[4 * 8 + 4].x(), c.geometry.laser_points[4 * 8 + 4].y(), z);
  for (int m = 0; m < c.num_measurements(); ++m) {
    const int b = c.time.BinOfPath(2 * (x - c.geometry.laser_points[m]).norm());
    if (b >= 0) c.histogram(m)[b] = 1.0f;
  }
  auto lct = MakeMethod("lct");
  ASSERT_TRUE(lct.ok());
  ReconSummary s1, s2;
  auto v1 = (*lct)->Reconstruct(c, ReconOptions{}, &s1);
  ASSERT_TRUE(v1.ok()) << v1.status().ToString();
  const long plans = FftPlansCreated();
  auto v2 = (*lct)->Reconstruct(c, ReconOptions{}, &s2);
  ASSERT_TRUE(v2.ok());
  EXPECT_EQ(FftPlansCreated(), plans);
  EXPECT_TRUE(s2.parameters["plans_reused"].get<bool>());
  EXPECT_EQ(v1->values, v2->values);
  // The point is found where it is.
  size_t best = 0;
  for (size_t i = 0; i < v1->values.size(); ++i)
    if (v1->values[i] > v1->values[best]) best = i;
  const int iz = static_cast<int>(best % v1->nz), iy = static_cast<int>(best / v1->nz % v1->ny);
  const int ix = static_cast<int>(best / v1->nz / v1->ny);
  EXPECT_EQ(ix, 4);
  EXPECT_EQ(iy, 4);
  EXPECT_NEAR(v1->z[iz], z, 2 * bin);
}

TEST(Fft, PaddedTransformMatchesTheFullOne) {
  const int nx = 6, ny = 5, m = 8;
  const std::vector<int> dims = {2 * nx, 2 * ny, 2 * m};
  auto padded = PaddedFft3::Make(nx, ny, m, 2);
  auto full_r2c = FftPlan::Make(FftPlan::Kind::kR2C, dims, 1);
  auto full_c2r = FftPlan::Make(FftPlan::Kind::kC2R, dims, 1);
  ASSERT_TRUE(padded && full_r2c && full_c2r);
  const size_t nr = FftPlan::RealSize(dims), nc = FftPlan::ComplexSize(dims);
  ASSERT_EQ(padded->real_size(), nr);
  ASSERT_EQ(padded->complex_size(), nc);
  FftwBuffer<float> real(nr), out_full(nr), out_padded(nr);
  FftwBuffer<cfloat> spec_full(nc), spec_padded(nc);
  real.Zero();
  for (int ix = 0; ix < nx; ++ix)
    for (int iy = 0; iy < ny; ++iy)
      for (int iz = 0; iz < m; ++iz)
        real[(static_cast<size_t>(ix) * 2 * ny + iy) * 2 * m + iz] =
            std::sin(1.0f + ix + 3.0f * iy + 7.0f * iz);
  full_r2c->Execute(real.data(), spec_full.data());
  for (size_t i = 0; i < nc; ++i) spec_padded[i] = cfloat(99.0f, -1.0f);  // overwritten entirely
  padded->Forward(real.data(), spec_padded.data());
  for (size_t i = 0; i < nc; ++i) ASSERT_LT(std::abs(spec_full[i] - spec_padded[i]), 1e-4f) << i;
  full_c2r->Execute(spec_full.data(), out_full.data());
  padded->Inverse(spec_padded.data(), out_padded.data());
  for (int ix = 0; ix < nx; ++ix)
    for (int iy = 0; iy < ny; ++iy)
      for (int iz = 0; iz < m; ++iz) {
        const size_t i = (static_cast<size_t>(ix) * 2 * ny + iy) * 2 * m + iz;
        ASSERT_NEAR(out_padded[i], out_full[i], 1e-3f) << i;
        ASSERT_NEAR(out_padded[i], real[i] * nr, 1e-3f) << i;  // unnormalised round trip
      }
}

}  // namespace
}  // namespace umbra::recon
