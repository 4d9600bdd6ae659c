// recon/evaluate.h: the ground-truth depth map of a scene and the metrics against it.
#include "recon/evaluate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace umbra::recon {
namespace {

Mesh Square(double x0, double x1, double y0, double y1, double z) {
  Mesh m;
  m.vertices = {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
  m.faces = {{0, 2, 1}, {0, 3, 2}};
  return m;
}

TEST(Evaluate, TruthDepthAndMetrics) {
  std::vector<double> xs, ys;
  for (int i = 0; i < 10; ++i) xs.push_back(-0.45 + 0.1 * i), ys.push_back(-0.45 + 0.1 * i);
  Mesh truth = Square(-0.2, 0.2, -0.2, 0.2, 0.5);   // covers the 4x4 centre pixels
  truth.Append(Square(-0.1, 0.1, -0.1, 0.1, 0.3));  // nearer: wins where it covers (2x2)
  const Image t = TruthDepthMap(truth, xs, ys);
  int valid = 0;
  for (float z : t.pixels) valid += !std::isnan(z);
  EXPECT_EQ(valid, 16);
  EXPECT_FLOAT_EQ(t.at(5, 5), 0.3f);
  EXPECT_FLOAT_EQ(t.at(3, 3), 0.5f);

  Image r = t;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  r.at(3, 3) = nan;     // one missing
  r.at(6, 3) += 0.02f;  // one with 2 cm error
  r.at(0, 0) = 0.4f;    // two excess
  r.at(9, 9) = 0.4f;
  const Evaluation e = EvaluateDepth(r, t, 0.01);
  EXPECT_EQ(e.truth_pixels, 16);
  EXPECT_EQ(e.both_pixels, 15);
  EXPECT_NEAR(e.coverage, 15.0 / 16, 1e-12);
  EXPECT_NEAR(e.median_abs_depth_error_m, 0.0, 1e-7);
  EXPECT_NEAR(e.mean_abs_depth_error_m, 0.02 / 15, 1e-7);
  EXPECT_EQ(e.excess_pixels, 2);
  EXPECT_NEAR(e.excess_area_m2, 0.02, 1e-12);
  const ErrorMaps maps = MakeErrorMaps(r, t);
  EXPECT_EQ(maps.silhouette.at(3, 3), -1.0f);         // missing
  EXPECT_EQ(maps.silhouette.at(0, 0), 1.0f);          // excess
  EXPECT_TRUE(std::isnan(maps.silhouette.at(0, 9)));  // background
  EXPECT_TRUE(std::isnan(maps.abs_error_m.at(3, 3)));
  EXPECT_NEAR(maps.abs_error_m.at(4, 4), std::abs(r.at(4, 4) - t.at(4, 4)), 1e-7);
}

}  // namespace
}  // namespace umbra::recon
