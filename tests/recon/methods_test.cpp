// Every method on captures rendered by the simulator (sim/transient_renderer.h): a plate at a known depth,
// the letter T's silhouette, non-confocal layouts, wall legs in the time axis, thread-count independence.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "core/median.h"
#include "recon/evaluate.h"
#include "recon/internal/backprojection.h"
#include "recon/method.h"
#include "recon/preprocess.h"
#include "recon/surface.h"
#include "sim/scenes.h"
#include "sim/transient_renderer.h"

namespace umbra::recon {
namespace {

constexpr double kBinPs = 32.0;  // 9.6 mm of path, 4.8 mm of depth per bin (confocal)
const double kBinDepth = 0.5 * SecondsToMetres(PicosecondsToSeconds(kBinPs));

Capture Render(const std::string& scene, double depth, double size, ScanGeometry geometry, int bins,
               bool wall_legs = false) {
  sim::SceneOptions so;
  so.depth_m = depth;
  so.size_m = size;
  auto mesh = sim::MakeScene(scene, so);
  EXPECT_TRUE(mesh.ok()) << mesh.status().ToString();
  Capture c;
  c.geometry = std::move(geometry);
  c.time = TimeAxis{bins, PicosecondsToSeconds(kBinPs), 0.0, wall_legs};
  if (wall_legs) {
    c.geometry.laser_origin = Eigen::Vector3d(0.3, 0.1, -1.0);
    c.geometry.sensor_origin = Eigen::Vector3d(-0.2, 0.0, -1.2);
    c.time.bins += 300;  // room for the legs
  }
  const Status st = sim::RenderTransients(*mesh, sim::RenderOptions{}, &c);
  EXPECT_TRUE(st.ok()) << st.ToString();
  return c;
}

const Capture& PlateConfocal() {
  static const Capture c = Render("builtin:plate", 0.5, 0.3, ScanGeometry::ConfocalGrid({32, 32}, 0.6), 256);
  return c;
}

// Median depth of the depth map over the columns with |x|, |y| < r.
double CentralDepth(const Volume& v, double r, int* count) {
  SurfaceOptions so;
  const DepthMap d = ExtractDepthMap(v, so);
  std::vector<double> z;
  for (int ix = 0; ix < v.nx; ++ix)
    for (int iy = 0; iy < v.ny; ++iy) {
      const float zz = d.depth.at(ImageCol(ix, v.nx), ImageRow(iy, v.ny));
      if (std::abs(v.x[ix]) < r && std::abs(v.y[iy]) < r && !std::isnan(zz)) z.push_back(zz);
    }
  *count = static_cast<int>(z.size());
  if (z.empty()) return -1;
  return Median(z);
}

ReconOptions OptionsFor(const std::string& method) {
  ReconOptions o;
  if (method == "bp" || method == "fbp" || method == "phasor") {
    o.volume = Bounds{-0.3, 0.3, -0.3, 0.3, 0.4, 0.6};
    o.voxels = 48;  // 4.2 mm in z, finer than a bin
  }
  return o;
}

class EveryMethod : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryMethod, RecoversAPlateWithinOneBinOfDepth) {
  auto method = MakeMethod(GetParam());
  ASSERT_TRUE(method.ok());
  ReconSummary summary;
  auto vol = (*method)->Reconstruct(PlateConfocal(), OptionsFor(GetParam()), &summary);
  ASSERT_TRUE(vol.ok()) << vol.status().ToString();
  int count = 0;
  const double z = CentralDepth(*vol, 0.1, &count);
  EXPECT_GE(count, 16);
  EXPECT_NEAR(z, 0.5, kBinDepth) << GetParam();
  EXPECT_EQ(summary.method, GetParam());
  EXPECT_GT(summary.total_s(), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Recon, EveryMethod, ::testing::Values("bp", "fbp", "lct", "fk", "phasor"));

class LetterMethod : public ::testing::TestWithParam<std::string> {};

TEST_P(LetterMethod, RecoversTheSilhouetteOfT) {
  sim::SceneOptions so;
  so.depth_m = 0.5;
  so.size_m = 0.5;
  auto truth = sim::MakeScene("builtin:T", so);
  ASSERT_TRUE(truth.ok());
  static const Capture c = Render("builtin:T", 0.5, 0.5, ScanGeometry::ConfocalGrid({32, 32}, 0.8), 256);
  auto method = MakeMethod(GetParam());
  ASSERT_TRUE(method.ok());
  ReconOptions o;
  if (GetParam() == "phasor") o.volume = Bounds{-0.4, 0.4, -0.4, 0.4, 0.3, 0.7}, o.voxels = 64;
  auto vol = (*method)->Reconstruct(c, o, nullptr);
  ASSERT_TRUE(vol.ok()) << vol.status().ToString();
  const DepthMap d = ExtractDepthMap(*vol, SurfaceOptions{});
  const Image t = TruthDepthMap(*truth, vol->x, vol->y);
  const Evaluation e = EvaluateDepth(d.depth, t, vol->voxel_size_x() * vol->voxel_size_y());
  EXPECT_GT(e.truth_pixels, 50);
  EXPECT_GE(e.coverage, 0.8) << GetParam() << " " << e.ToJson().dump();
  EXPECT_LT(e.median_abs_depth_error_m, 0.02) << GetParam();
  EXPECT_LT(e.excess_fraction, 0.75) << GetParam() << " " << e.ToJson().dump();
}

INSTANTIATE_TEST_SUITE_P(Recon, LetterMethod, ::testing::Values("lct", "fk", "phasor"));

TEST(NonConfocal, PlateDepthFromASingleLaserPoint) {
  const Capture c = Render("builtin:plate", 0.5, 0.3,
                           ScanGeometry::SingleLaserGrid(Eigen::Vector3d(0.05, 0, 0), {24, 24}, 0.6), 256);
  for (const std::string name : {"bp", "phasor", "fk"}) {
    auto method = MakeMethod(name);
    ASSERT_TRUE(method.ok());
    ReconOptions o = OptionsFor(name);
    if (name != "fk") o.voxels = 40;
    ReconSummary s;
    auto vol = (*method)->Reconstruct(c, o, &s);
    ASSERT_TRUE(vol.ok()) << name << ": " << vol.status().ToString();
    int count = 0;
    const double z = CentralDepth(*vol, 0.08, &count);
    EXPECT_GE(count, 4) << name;
    EXPECT_NEAR(z, 0.5, 1.5 * kBinDepth) << name << " " << s.ToJson().dump();
  }
}

TEST(WallLegs, AreRemovedBeforeReconstruction) {
  const Capture c = Render("builtin:plate", 0.5, 0.3, ScanGeometry::ConfocalGrid({16, 16}, 0.6), 256, true);
  ASSERT_TRUE(c.time.includes_wall_legs);
  auto method = MakeMethod("lct");
  ASSERT_TRUE(method.ok());
  ReconSummary s;
  auto vol = (*method)->Reconstruct(c, ReconOptions{}, &s);
  ASSERT_TRUE(vol.ok()) << vol.status().ToString();
  EXPECT_TRUE(s.used["wall_legs_removed"].get<bool>());
  int count = 0;
  EXPECT_NEAR(CentralDepth(*vol, 0.1, &count), 0.5, kBinDepth);
}

TEST(Backprojection, LightConeFormEqualsDirectSummationOnConfocalScans) {
  // bp on a confocal planar scan runs as a light-cone convolution; it must agree with the direct
  // ellipsoidal (here spherical) sum over the same voxels.
  ReconOptions o;
  o.volume = Bounds{-0.3, 0.3, -0.3, 0.3, 0.3, 0.7};
  o.voxels = 32;  // lateral voxels on the 32 x 32 scan points
  auto bp = MakeMethod("bp");
  ASSERT_TRUE(bp.ok());
  auto cone = (*bp)->Reconstruct(PlateConfocal(), o, nullptr);
  ASSERT_TRUE(cone.ok()) << cone.status().ToString();
  auto prep = Prepare(PlateConfocal(), o);
  ASSERT_TRUE(prep.ok());
  const Volume direct = Backproject(*prep, *o.volume, 32, 32, 32, 2);
  ASSERT_EQ(cone->values.size(), direct.values.size());
  double ab = 0, aa = 0, bb = 0;
  for (size_t i = 0; i < direct.values.size(); ++i) {
    ab += cone->values[i] * direct.values[i];
    aa += cone->values[i] * cone->values[i];
    bb += direct.values[i] * direct.values[i];
  }
  EXPECT_GT(ab / std::sqrt(aa * bb), 0.97);
}

TEST(SensorModel, BackgroundIsSubtractedAndReported) {
  // The plate with a flat background of 0.2 of its peak per bin, and the SensorModel that says so.
  Capture c = PlateConfocal();
  float peak = 0;
  for (float v : c.histograms) peak = std::max(peak, v);
  SensorModel sm = SensorModel::Ideal();
  sm.background_counts_per_bin = 0.2 * peak;
  c.sensor_model = sm;
  for (float& v : c.histograms) v += static_cast<float>(sm.background_counts_per_bin);
  for (const std::string name : {"lct", "fk", "phasor"}) {
    auto method = MakeMethod(name);
    ASSERT_TRUE(method.ok());
    ReconSummary s;
    auto vol = (*method)->Reconstruct(c, OptionsFor(name), &s);
    ASSERT_TRUE(vol.ok());
    EXPECT_TRUE(s.used["sensor_model"]["applied"].get<bool>()) << name;
    EXPECT_NEAR(s.used["sensor_model"]["background_subtracted_per_bin"].get<double>(), 0.2 * peak,
                1e-3 * peak);
    int count = 0;
    EXPECT_NEAR(CentralDepth(*vol, 0.1, &count), 0.5, kBinDepth) << name;
  }
}

TEST(Threads, ResultsDoNotDependOnTheThreadCount) {
  for (const std::string name : {"lct", "fk", "phasor", "fbp"}) {
    auto method = MakeMethod(name);
    ASSERT_TRUE(method.ok());
    ReconOptions o = OptionsFor(name);
    o.threads = 1;
    auto a = (*method)->Reconstruct(PlateConfocal(), o, nullptr);
    o.threads = 2;
    auto b = (*method)->Reconstruct(PlateConfocal(), o, nullptr);
    ASSERT_TRUE(a.ok() && b.ok());
    const float peak = a->max_value();
    float diff = 0;
    for (size_t i = 0; i < a->values.size(); ++i)
      diff = std::max(diff, std::abs(a->values[i] - b->values[i]));
    EXPECT_LE(diff, 1e-4f * peak) << name;
  }
}

}  // namespace
}  // namespace umbra::recon
