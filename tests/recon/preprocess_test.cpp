// recon/preprocess.h: histogram shifts (pile-up correction: pile_up_test.cpp), wall-leg removal, the sensor
// model's background, downsampling and gating, the confocal cube and the midpoint approximation.
#include "recon/preprocess.h"

#include <gtest/gtest.h>

#include <cmath>

namespace umbra::recon {
namespace {

TEST(Preprocess, ShiftHistogramMovesLaterAndInterpolates) {
  const std::vector<float> in = {0, 1, 0, 0, 0};
  std::vector<float> out(5);
  ShiftHistogram(in.data(), 5, 2.0, out.data());
  EXPECT_FLOAT_EQ(out[3], 1.0f);
  ShiftHistogram(in.data(), 5, -0.5, out.data());
  EXPECT_FLOAT_EQ(out[0], 0.5f);
  EXPECT_FLOAT_EQ(out[1], 0.5f);
}

Capture OnePeakCapture(double path_m, bool wall_legs) {
  const double bin_m = 0.01;
  Capture c =
      Capture::Zeros(ScanGeometry::ConfocalGrid({4, 4}, 0.4), TimeAxis::FromPath(400, bin_m, 0.0, wall_legs));
  c.geometry.laser_origin = c.geometry.sensor_origin = Eigen::Vector3d(0, 0, -1.0);
  for (int m = 0; m < c.num_measurements(); ++m) {
    double p = path_m;
    if (wall_legs) {
      const auto pr = c.geometry.pair(m);
      p += (c.geometry.laser_points[pr.laser] - c.geometry.laser_origin).norm() +
           (c.geometry.sensor_points[pr.sensor] - c.geometry.sensor_origin).norm();
    }
    c.histogram(m)[c.time.BinOfPath(p)] = 10.0f;
  }
  return c;
}

TEST(Preprocess, WallLegsAreRemovedPerMeasurement) {
  const Capture c = OnePeakCapture(1.005, /*wall_legs=*/true);
  auto p = Prepare(c, ReconOptions{});
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_FALSE(p->time.includes_wall_legs);
  EXPECT_TRUE(p->used["wall_legs_removed"].get<bool>());
  for (int m = 0; m < p->num_measurements(); ++m) {
    const float* h = p->histogram(m);
    double sum = 0, mean = 0;
    for (int t = 0; t < p->time.bins; ++t) sum += h[t], mean += h[t] * p->time.bin_centre_m(t);
    EXPECT_NEAR(mean / sum, 1.005, 0.011) << "measurement " << m;
  }
}

TEST(Preprocess, SensorModelBackgroundDownsampleAndGate) {
  Capture c = OnePeakCapture(1.005, false);
  SensorModel sm = SensorModel::Ideal();
  sm.background_counts_per_bin = 2.0;
  c.sensor_model = sm;
  for (float& v : c.histograms) v += 2.0f;
  ReconOptions o;
  o.downsample = 2;
  o.gate_m = 0.5;
  auto p = Prepare(c, o);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->time.bins, 200);
  EXPECT_NEAR(p->time.bin_width_m(), 0.02, 1e-12);
  EXPECT_TRUE(p->used["sensor_model"]["applied"].get<bool>());
  const float* h = p->histogram(0);
  EXPECT_NEAR(h[50], 10.0f, 1e-3);  // the peak, background removed (2 bins summed)
  EXPECT_NEAR(h[120], 0.0f, 1e-3);  // background removed
  EXPECT_EQ(p->used["gated_bins"].get<int>(), 25);
  o.use_sensor_model = false;
  auto raw = Prepare(c, o);
  ASSERT_TRUE(raw.ok());
  EXPECT_NEAR(raw->histogram(0)[120], 4.0f, 1e-4);
}

TEST(Preprocess, ConfocalCubeAndMidpointApproximation) {
  const Capture c = OnePeakCapture(1.005, false);
  auto p = Prepare(c, ReconOptions{});
  ASSERT_TRUE(p.ok());
  auto cube = ToConfocalCube(*p, /*bins_pow2=*/true);
  ASSERT_TRUE(cube.ok()) << cube.status().ToString();
  EXPECT_EQ(cube->bins, 512);
  EXPECT_EQ(cube->nx, 4);
  EXPECT_NEAR(cube->dx, 0.1, 1e-12);
  EXPECT_NEAR(cube->x0, -0.15, 1e-12);

  // Non-confocal: one laser point at the centre; a point straight below midpoint m at depth z has path
  // d = 2 sqrt(z^2 + h^2) (h = |l - s| / 2) and must land at confocal path 2 z.
  const double z = 0.5, bin = 0.005;
  Capture nc = Capture::Zeros(ScanGeometry::SingleLaserGrid(Eigen::Vector3d::Zero(), {8, 8}, 0.8),
                              TimeAxis::FromPath(400, bin, 0.0, false));
  for (int m = 0; m < nc.num_measurements(); ++m) {
    const auto pr = nc.geometry.pair(m);
    const double h = 0.5 * (nc.geometry.laser_points[pr.laser] - nc.geometry.sensor_points[pr.sensor]).norm();
    nc.histogram(m)[nc.time.BinOfPath(2 * std::sqrt(z * z + h * h))] = 1.0f;
  }
  auto pn = Prepare(nc, ReconOptions{});
  ASSERT_TRUE(pn.ok());
  auto mc = ToConfocalCube(*pn, false);
  ASSERT_TRUE(mc.ok()) << mc.status().ToString();
  EXPECT_TRUE(mc->used["midpoint_approximation"].get<bool>());
  for (int ix = 0; ix < mc->nx; ++ix) {
    const float* col = mc->column(ix, ix);
    int best = 0;
    for (int b = 0; b < mc->bins; ++b)
      if (col[b] > col[best]) best = b;
    EXPECT_NEAR((best + 0.5) * bin, 2 * z, 1.5 * bin) << ix;
  }
}

}  // namespace
}  // namespace umbra::recon
