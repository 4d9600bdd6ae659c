// core/figure_axes.h: round ticks, tick labels, the robust colour range.
#include "core/figure_axes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace umbra {
namespace {

TEST(FigureAxes, LinearTicksAreRoundAndInside) {
  EXPECT_EQ(LinearTicks(0, 1), (std::vector<double>{0, 0.2, 0.4, 0.6000000000000001, 0.8, 1}));
  // A backwards axis (wall view: largest x at the left) ticks the same values.
  EXPECT_EQ(LinearTicks(0.5, -0.5), LinearTicks(-0.5, 0.5));
  const std::vector<double> t = LinearTicks(-0.37, 0.41);
  ASSERT_GE(t.size(), 3u);
  EXPECT_GE(t.front(), -0.37);
  EXPECT_LE(t.back(), 0.41);
  EXPECT_EQ(std::count(t.begin(), t.end(), 0.0), 1);  // an exact zero among them
  EXPECT_EQ(LogTicks(0.5, 2000), (std::vector<double>{1, 10, 100, 1000}));
  EXPECT_TRUE(LogTicks(0, 10).empty());
}

TEST(FigureAxes, TickLabelsHaveTheDecimalsTheStepNeeds) {
  EXPECT_EQ(TickLabel(0.25, 0.05), "0.25");
  EXPECT_EQ(TickLabel(-1, 0.5), "-1.0");
  EXPECT_EQ(TickLabel(2, 1), "2");
  EXPECT_EQ(TickLabel(0, 0.1), "0");
  EXPECT_EQ(TickLabel(200000, 100000), "2e+05");
}

TEST(FigureAxes, NoiseOutliersDoNotSetTheRobustRange) {
  // A plate at 0.5 m with 1 mm of noise and 1 % of its pixels found far off (at 0.1 and 1.9 m).
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.5f, 0.001f);
  std::vector<float> depth(4000);
  for (float& z : depth) z = noise(rng);
  for (int i = 0; i < 20; ++i) depth[i * 7] = 0.1f, depth[i * 11 + 3] = 1.9f;
  depth[5] = NAN;
  const ValueRange r = RobustRange(depth);
  EXPECT_GT(r.lo, 0.49);
  EXPECT_LT(r.hi, 0.51);
  EXPECT_LT(r.lo, 0.498);  // the plate's own spread (+-2 sigma) is inside
  EXPECT_GT(r.hi, 0.502);
  // A minimum span keeps the noise from filling the scale: 1 mm of noise in a 10 cm range.
  RobustRangeOptions o;
  o.min_span = 0.1;
  const ValueRange wide = RobustRange(depth, o);
  EXPECT_NEAR(wide.hi - wide.lo, 0.1, 1e-6);
  EXPECT_NEAR(0.5 * (wide.lo + wide.hi), 0.5, 1e-3);
  // Flat and empty pictures get a span, never a zero one.
  const std::vector<float> flat(10, 2.0f), none(3, NAN);
  EXPECT_GT(RobustRange(flat).hi, RobustRange(flat).lo);
  EXPECT_EQ(RobustRange(none).lo, 0.0);
  EXPECT_EQ(RobustRange(none).hi, 1.0);
  o.lo_quantile = 0.9, o.hi_quantile = 0.1;
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace umbra
