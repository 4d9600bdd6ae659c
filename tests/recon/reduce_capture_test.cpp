// ReduceCapture: every k-th point of a confocal grid or a grid of laser/sensor pairs, bins summed, early bins
// dropped; counts conserved.
#include "recon/diagnose/reduce_capture.h"

#include <gtest/gtest.h>

#include <numeric>

#include "core/units.h"

namespace umbra::recon::diagnose {
namespace {

Capture Ramp() {
  Capture c = Capture::Zeros(ScanGeometry::ConfocalGrid({8, 4}, 1.0), TimeAxis{20, 4e-12, 0.0, false});
  c.raw_counts.resize(c.histograms.size());
  for (size_t i = 0; i < c.histograms.size(); ++i) c.histograms[i] = static_cast<float>(c.raw_counts[i] = i);
  SensorModel s;
  s.gain.assign(32, 1.0);
  s.gain[1 * 4 + 1] = 2.0;  // the point (1, 1), kept with step 2
  c.sensor_model = s;
  return c;
}

TEST(ReduceCapture, KeepsTheCentrePointOfEachBlockAndSumsBins) {
  const Capture c = Ramp();
  auto r = ReduceCapture(c, ReduceOptions{2, 4, 4});
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->geometry.sensor_grid, (GridSize{4, 2}));
  EXPECT_EQ(r->num_measurements(), 8);
  EXPECT_EQ(r->time.bins, 4);
  EXPECT_DOUBLE_EQ(r->time.bin_width_s, 16e-12);
  EXPECT_DOUBLE_EQ(r->time.start_s, 16e-12);
  // Output point 0 is input point (1, 1) = measurement 5; its bins 4..7 sum into output bin 0.
  EXPECT_EQ(r->geometry.sensor_points[0], c.geometry.sensor_points[5]);
  const double expected = (5 * 20 + 4) + (5 * 20 + 5) + (5 * 20 + 6) + (5 * 20 + 7);
  EXPECT_EQ(r->raw_counts[0], expected);
  EXPECT_FLOAT_EQ(r->histograms[0], expected);
  EXPECT_DOUBLE_EQ(r->sensor_model->gain[0], 2.0);
  EXPECT_TRUE(r->Validate().ok());
}

// A galvo-like scan: (laser_i, sensor_i) pairs on an 8 x 4 grid, acquired in serpentine order.
TEST(ReduceCapture, KeepsPairsOfAGalvoGridAndTheirScanOrder) {
  Capture c = Ramp();
  ScanGeometry& g = c.geometry;
  g.layout = ScanLayout::kPairList;
  for (Eigen::Vector3d& p : g.sensor_points) p += Eigen::Vector3d(0.3, 0.0, 0.0);
  for (int ix = 0; ix < 8; ++ix)
    for (int k = 0; k < 4; ++k) c.acquisition_order.push_back(ix * 4 + (ix % 2 ? 3 - k : k));
  ASSERT_TRUE(c.Validate().ok());
  auto r = ReduceCapture(c, ReduceOptions{2, 1, 0});
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->num_measurements(), 8);
  // Output (ix, iy) is input (2 ix + 1, 2 iy + 1): its own laser and sensor point.
  for (int ix = 0; ix < 4; ++ix)
    for (int iy = 0; iy < 2; ++iy) {
      const int in = (2 * ix + 1) * 4 + 2 * iy + 1, out = ix * 2 + iy;
      EXPECT_EQ(r->geometry.laser_points[out], c.geometry.laser_points[in]);
      EXPECT_EQ(r->geometry.sensor_points[out], c.geometry.sensor_points[in]);
    }
  // Input columns 1, 3, 5, 7 run backwards (serpentine): so do the kept ones.
  EXPECT_EQ(r->acquisition_order, (std::vector<int>{1, 0, 3, 2, 5, 4, 7, 6}));
  EXPECT_TRUE(r->Validate().ok());
}

TEST(ReduceCapture, RefusesWhatItCannotReduce) {
  EXPECT_FALSE(ReduceCapture(Ramp(), ReduceOptions{1, 1, 20}).ok());  // no bins left
  EXPECT_FALSE(ReduceCapture(Ramp(), ReduceOptions{0, 1, 0}).ok());
  Capture list = Ramp();
  list.geometry = ScanGeometry::SingleLaserGrid({0, 0, 0}, {8, 4}, 1.0);
  EXPECT_FALSE(ReduceCapture(list, ReduceOptions{2, 1, 0}).ok());
}

}  // namespace
}  // namespace umbra::recon::diagnose
