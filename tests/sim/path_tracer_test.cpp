#include <gtest/gtest.h>

#include "sim/path_tracer.h"
#include "sim/scenes.h"
#include "sim/transient_renderer.h"
#include "tests/sim/sim_test_util.h"

namespace umbra::sim {
namespace {

using testing::RelativeL2;
using testing::Sum;

// Fast renderer and path tracer at three bounces on the same built-in scene and capture.
double FastVersusPathTraced(const std::string& scene, const SceneOptions& so, Capture capture,
                            std::int64_t samples) {
  auto mesh = MakeScene(scene, so);
  EXPECT_TRUE(mesh.ok()) << scene;
  if (!mesh.ok()) return 1.0;
  Capture fast = capture, traced = capture;
  EXPECT_TRUE(RenderTransients(*mesh, {}, &fast, nullptr).ok());
  PathTracerOptions o;
  o.samples_per_laser_point = samples;
  o.seed = 3;
  EXPECT_TRUE(PathTraceTransients(*mesh, o, &traced, nullptr).ok());
  return RelativeL2(traced.histograms, fast.histograms);
}

TEST(PathTracer, MatchesTheFastRendererOnATiltedPlate) {
  const SceneOptions tilted{.depth_m = 0.5, .size_m = 0.4, .tilt_deg = 30};
  Capture c = testing::ConfocalCapture(3, 0.8, 96, 0.01, 0.7);
  EXPECT_LT(FastVersusPathTraced("builtin:plate", tilted, c, 1 << 17), 0.02);
  // Non-confocal too (one laser, several sensors).
  Capture nc = Capture::Zeros(ScanGeometry::SingleLaserGrid({0.2, 0.1, 0.0}, {3, 3}, 0.8),
                              TimeAxis::FromPath(96, 0.01, 0.7, false));
  EXPECT_LT(FastVersusPathTraced("builtin:plate", tilted, nc, 1 << 18), 0.02);
}

TEST(PathTracer, MatchesTheFastRendererOnASphere) {
  EXPECT_LT(FastVersusPathTraced("builtin:sphere", {.depth_m = 0.6, .size_m = 0.3, .sphere_subdivisions = 2},
                                 testing::ConfocalCapture(3, 0.8, 64, 0.01, 0.8), 1 << 17),
            0.02);
}

TEST(PathTracer, MatchesTheFastRendererForAGlossyPlate) {
  SceneOptions so;
  so.tilt_deg = 15;
  so.material.brdf = BrdfModel::kBlinnPhong;
  so.material.specular = 0.5;
  so.material.shininess = 10;
  EXPECT_LT(
      FastVersusPathTraced("builtin:plate", so, testing::ConfocalCapture(2, 0.6, 96, 0.01, 0.8), 1 << 17),
      0.03);
}

TEST(PathTracer, InterreflectionsAddLightInABowl) {
  SceneOptions so;
  so.sphere_subdivisions = 2;
  auto bowl = MakeScene("builtin:bowl", so);
  ASSERT_TRUE(bowl.ok());
  Capture c3 = testing::ConfocalCapture(2, 0.4, 128, 0.01, 0.8), c5 = c3;
  PathTracerOptions o;
  o.samples_per_laser_point = 1 << 15;
  ASSERT_TRUE(PathTraceTransients(*bowl, o, &c3, nullptr).ok());
  o.max_bounces = 5;
  ASSERT_TRUE(PathTraceTransients(*bowl, o, &c5, nullptr).ok());
  // Same seed: the three-bounce part is identical, the rest is extra light arriving later.
  EXPECT_GT(Sum(c5.histograms), 1.1 * Sum(c3.histograms));
  for (int m = 0; m < c3.num_measurements(); ++m) {
    const auto a = c3.histogram(m), b = c5.histogram(m);
    int first_a = 0, first_b = 0;
    while (a[first_a] == 0) ++first_a;
    while (b[first_b] == 0) ++first_b;
    EXPECT_EQ(first_a, first_b);
  }
}

TEST(PathTracer, MinBouncesRecordsOnlyTheInterreflections) {
  SceneOptions so;
  so.sphere_subdivisions = 2;
  auto bowl = MakeScene("builtin:bowl", so);
  ASSERT_TRUE(bowl.ok());
  Capture all = testing::ConfocalCapture(2, 0.4, 128, 0.01, 0.8), three = all, later = all;
  PathTracerOptions o;
  o.samples_per_laser_point = 1 << 14;
  ASSERT_TRUE(PathTraceTransients(*bowl, o, &three, nullptr).ok());
  o.max_bounces = 5;
  ASSERT_TRUE(PathTraceTransients(*bowl, o, &all, nullptr).ok());
  o.min_bounces = 4;
  ASSERT_TRUE(PathTraceTransients(*bowl, o, &later, nullptr).ok());
  // Same seed, same paths: the full estimate is the three-bounce one plus the later bounces.
  ASSERT_GT(Sum(later.histograms), 0.05 * Sum(all.histograms));
  for (size_t i = 0; i < all.histograms.size(); ++i)
    EXPECT_NEAR(all.histograms[i], three.histograms[i] + later.histograms[i],
                1e-5f * all.histograms[i] + 1e-30f);
  o.min_bounces = 6;
  EXPECT_FALSE(PathTraceTransients(*bowl, o, &later, nullptr).ok());
}

TEST(PathTracer, IsDeterministicAcrossThreadCounts) {
  SceneOptions so;
  auto mesh = MakeScene("builtin:T", so);
  ASSERT_TRUE(mesh.ok());
  Capture a = testing::ConfocalCapture(2, 0.6, 64, 0.02, 0.8), b = a;
  PathTracerOptions o;
  o.samples_per_laser_point = 20000;
  o.threads = 1;
  ASSERT_TRUE(PathTraceTransients(*mesh, o, &a, nullptr).ok());
  o.threads = 2;
  ASSERT_TRUE(PathTraceTransients(*mesh, o, &b, nullptr).ok());
  EXPECT_EQ(a.histograms, b.histograms);
}

}  // namespace
}  // namespace umbra::sim
