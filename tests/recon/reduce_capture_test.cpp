// ReduceCapture: every k-th point of a confocal grid, bins summed, early bins dropped; counts conserved.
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

TEST(ReduceCapture, RefusesWhatItCannotReduce) {
  EXPECT_FALSE(ReduceCapture(Ramp(), ReduceOptions{1, 1, 20}).ok());  // no bins left
  EXPECT_FALSE(ReduceCapture(Ramp(), ReduceOptions{0, 1, 0}).ok());
  Capture list = Ramp();
  list.geometry = ScanGeometry::SingleLaserGrid({0, 0, 0}, {8, 4}, 1.0);
  EXPECT_FALSE(ReduceCapture(list, ReduceOptions{2, 1, 0}).ok());
}

}  // namespace
}  // namespace umbra::recon::diagnose
