#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/units.h"
#include "sim/internal/render_kernel.h"
#include "sim/scenes.h"
#include "sim/transient_renderer.h"
#include "tests/sim/sim_test_util.h"

namespace umbra::sim {
namespace {

using testing::ConfocalCapture;
using testing::RelativeL2;
using testing::Square;
using testing::Sum;

// The design formula at one surface point (per unit area), for the analytic checks.
double PointTransport(const Eigen::Vector3d& x, const Eigen::Vector3d& n, const Eigen::Vector3d& l,
                      const Eigen::Vector3d& s, double albedo) {
  const Eigen::Vector3d wl = Eigen::Vector3d::UnitZ(), ws = Eigen::Vector3d::UnitZ();
  const double r1 = (x - l).norm(), r2 = (x - s).norm();
  const double cl = std::max(0.0, wl.dot(x - l) / r1), cs = std::max(0.0, ws.dot(x - s) / r2);
  const double ci = std::max(0.0, n.dot(l - x) / r1), co = std::max(0.0, n.dot(s - x) / r2);
  return albedo / kPi * cl * ci * co * cs / (r1 * r1 * r2 * r2);
}

TEST(Renderer, SmallPatchFarFromTheWallMatchesThePointSourceFormula) {
  const Eigen::Vector3d centre(0.1, 0.05, 1.5);
  Mesh patch = Square(centre, 0.002, 20.0);
  patch.albedo = 0.7;
  Capture c = Capture::Zeros(ScanGeometry::SingleLaserGrid({0.2, -0.1, 0.0}, {3, 2}, 0.6),
                             TimeAxis::FromPath(4096, 0.001, 2.0, false));
  RenderSummary summary;
  ASSERT_TRUE(RenderTransients(patch, {}, &c, &summary).ok());
  for (int m = 0; m < c.num_measurements(); ++m) {
    const MeasurementPair p = c.geometry.pair(m);
    const Eigen::Vector3d l = c.geometry.laser_points[p.laser], s = c.geometry.sensor_points[p.sensor];
    const double expected = PointTransport(centre, patch.face_normal(0), l, s, 0.7) * patch.total_area();
    EXPECT_NEAR(Sum(c.histogram(m)), expected, 1e-4 * expected) << "measurement " << m;
    // All of it at the time of flight of the centre (the patch spans far less than a bin).
    const int bin = c.time.BinOfPath((centre - l).norm() + (centre - s).norm());
    const auto h = c.histogram(m);
    EXPECT_NEAR(h[bin - 1] + h[bin] + h[bin + 1], expected, 1e-4 * expected);
  }
}

TEST(Renderer, EnergyIsConservedAgainstSurfaceQuadrature) {
  const Mesh plate = Square({0.05, 0.0, 0.6}, 0.5, 30.0);  // two triangles only
  Capture c = ConfocalCapture(4, 1.0, 2048, 0.002);
  ASSERT_TRUE(RenderTransients(plate, {}, &c, nullptr).ok());
  // Midpoint quadrature on a fine grid over the plate.
  const Eigen::Vector3d n = plate.face_normal(0);
  const Eigen::Vector3d o = plate.vertices[0], ex = plate.vertices[1] - o, ey = plate.vertices[3] - o;
  const int k = 400;
  for (int m = 0; m < c.num_measurements(); ++m) {
    const Eigen::Vector3d l = c.geometry.laser_points[m];
    double integral = 0.0;
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j)
        integral += PointTransport(o + (i + 0.5) / k * ex + (j + 0.5) / k * ey, n, l, l, 1.0);
    integral *= plate.total_area() / (k * k);
    EXPECT_NEAR(Sum(c.histogram(m)), integral, 2e-3 * integral) << "measurement " << m;
  }
}

TEST(Renderer, NothingArrivesBeforeTheTimeOfFlight) {
  SceneOptions so;
  so.depth_m = 0.7;
  so.size_m = 0.3;
  auto sphere = MakeScene("builtin:sphere", so);
  ASSERT_TRUE(sphere.ok());
  Capture c = ConfocalCapture(5, 1.0, 512, 0.004, 0.8);
  ASSERT_TRUE(RenderTransients(*sphere, {}, &c, nullptr).ok());
  for (int m = 0; m < c.num_measurements(); ++m) {
    const double first = 2.0 * ((Eigen::Vector3d(0, 0, 0.7) - c.geometry.laser_points[m]).norm() - 0.15);
    const auto h = c.histogram(m);
    int first_nonzero = -1;
    for (int b = 0; b < c.time.bins && first_nonzero < 0; ++b)
      if (h[b] != 0.0f) first_nonzero = b;
    ASSERT_GE(first_nonzero, 0);
    // Inscribed polygon: its surface is at most a little behind the sphere's.
    EXPECT_GE(c.time.path_start_m() + (first_nonzero + 1) * c.time.bin_width_m(), first - 1e-9);
    EXPECT_LE(c.time.path_start_m() + first_nonzero * c.time.bin_width_m(), first + 0.02);
  }
}

TEST(Renderer, LaserAndSensorAreReciprocal) {
  const Mesh plate = Square({0.0, 0.1, 0.5}, 0.3, -25.0);
  Capture c = Capture::Zeros(ScanGeometry::LaserSensorGrids({3, 3}, 0.8, {3, 3}, 0.8),
                             TimeAxis::FromPath(512, 0.003, 0.6, false));
  ASSERT_TRUE(RenderTransients(plate, {}, &c, nullptr).ok());
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j) {
      const auto a = c.histogram(i * 9 + j), b = c.histogram(j * 9 + i);
      EXPECT_LT(RelativeL2(a, b), 1e-5) << i << " " << j;
    }
}

TEST(Renderer, CoarseMeshesMatchFineOnes) {
  const Mesh coarse = Square({0.0, 0.0, 0.5}, 0.5, 35.0);
  const Mesh fine = RefineMesh(coarse, 0.004);
  ASSERT_GT(fine.num_faces(), 10000);
  Capture a = ConfocalCapture(4, 0.8, 512, 0.003, 0.6), b = a;
  ASSERT_TRUE(RenderTransients(coarse, {}, &a, nullptr).ok());
  ASSERT_TRUE(RenderTransients(fine, {}, &b, nullptr).ok());
  EXPECT_LT(RelativeL2(a.histograms, b.histograms), 0.01);
}

TEST(Renderer, ResultsDoNotDependOnTheThreadCount) {
  SceneOptions so;
  auto mesh = MakeScene("builtin:S", so);
  ASSERT_TRUE(mesh.ok());
  Capture a = ConfocalCapture(6, 1.0, 256, 0.005, 0.5), b = a;
  RenderOptions o;
  o.threads = 1;
  ASSERT_TRUE(RenderTransients(*mesh, o, &a, nullptr).ok());
  o.threads = 3;
  ASSERT_TRUE(RenderTransients(*mesh, o, &b, nullptr).ok());
  EXPECT_EQ(a.histograms, b.histograms);
}

TEST(Renderer, FloatFastPathAgreesWithTheDoubleKernel) {
  const Mesh plate = RefineMesh(Square({0.1, 0.0, 0.6}, 0.4, 40.0), 0.05);
  Capture a = Capture::Zeros(ScanGeometry::LaserSensorGrids({2, 2}, 0.6, {3, 3}, 0.6),
                             TimeAxis::FromPath(512, 0.003, 0.7, false));
  Capture b = a;
  RenderOptions o;
  ASSERT_TRUE(RenderTransients(plate, o, &a, nullptr).ok());
  o.float_kernel = false;
  ASSERT_TRUE(RenderTransients(plate, o, &b, nullptr).ok());
  EXPECT_LT(RelativeL2(a.histograms, b.histograms), 1e-4);
}

// The diagnosis' non_lambertian fit combines two renders instead of rendering each glossy weight ks:
// Blinn-Phong is (1 - ks) Lambertian + ks lobe, and the renderer's element weights are linear in the BRDF.
TEST(Renderer, GlossyTransportIsLinearInTheSpecularWeight) {
  const Mesh lambertian = RefineMesh(Square({0.1, 0.0, 0.6}, 0.4, 30.0), 0.05);
  Capture diffuse = ConfocalCapture(4, 0.8, 512, 0.003, 0.6), lobe = diffuse, mixed = diffuse;
  RenderOptions o;
  o.float_kernel = false;
  ASSERT_TRUE(RenderTransients(lambertian, o, &diffuse, nullptr).ok());
  Mesh glossy = lambertian;
  glossy.material.brdf = BrdfModel::kBlinnPhong;
  glossy.material.shininess = 30.0;
  glossy.material.specular = 1.0;
  ASSERT_TRUE(RenderTransients(glossy, o, &lobe, nullptr).ok());
  glossy.material.specular = 0.3;
  ASSERT_TRUE(RenderTransients(glossy, o, &mixed, nullptr).ok());
  std::vector<float> combined(mixed.histograms.size());
  for (size_t i = 0; i < combined.size(); ++i)
    combined[i] = static_cast<float>(0.7 * diffuse.histograms[i] + 0.3 * lobe.histograms[i]);
  EXPECT_LT(RelativeL2(combined, mixed.histograms), 1e-6);
  EXPECT_GT(RelativeL2(diffuse.histograms, mixed.histograms), 0.05) << "the lobe must matter here";
}

TEST(Renderer, VisibilityRemovesHiddenSurfaces) {
  Mesh scene = Square({0.0, 0.0, 0.3}, 0.4);   // in front
  scene.Append(Square({0.0, 0.0, 0.6}, 0.1));  // behind it, fully shadowed from the centre point
  const Mesh front = Square({0.0, 0.0, 0.3}, 0.4);
  Capture a = Capture::Zeros(ScanGeometry::SingleLaserGrid({0, 0, 0}, {1, 1}, 0.01),
                             TimeAxis::FromPath(512, 0.004, 0.0, false));
  Capture b = a, c = a;
  RenderOptions o;
  o.visibility = true;
  ASSERT_TRUE(RenderTransients(scene, o, &a, nullptr).ok());
  ASSERT_TRUE(RenderTransients(front, o, &b, nullptr).ok());
  o.visibility = false;
  ASSERT_TRUE(RenderTransients(scene, o, &c, nullptr).ok());
  EXPECT_LT(RelativeL2(a.histograms, b.histograms), 1e-6);
  EXPECT_GT(RelativeL2(c.histograms, b.histograms), 1e-3);
}

TEST(Renderer, IrfConvolutionKeepsEnergyAndShiftsByTheOffset) {
  const Mesh plate = Square({0.0, 0.0, 0.5}, 0.05);
  Capture a = ConfocalCapture(1, 0.01, 1024, 0.001, 0.5), b = a;
  RenderOptions o;
  ASSERT_TRUE(RenderTransients(plate, o, &a, nullptr).ok());
  o.convolve_irf = true;
  Irf irf;
  irf.sigma_ps = 40;
  irf.offset_ps = 100;
  o.irf = irf;
  ASSERT_TRUE(RenderTransients(plate, o, &b, nullptr).ok());
  EXPECT_NEAR(Sum(a.histograms), Sum(b.histograms), 1e-5 * Sum(a.histograms));
  auto mean = [](std::span<const float> h) {
    double s = 0, w = 0;
    for (size_t i = 0; i < h.size(); ++i) s += h[i] * (i + 0.5), w += h[i];
    return s / w;
  };
  const double shift_bins = SecondsToMetres(100e-12) / 0.001;
  EXPECT_NEAR(mean(b.histograms) - mean(a.histograms), shift_bins, 0.5);
}

TEST(Renderer, WallLegsShiftTheTimeAxis) {
  const Mesh plate = Square({0.0, 0.0, 0.5}, 0.2);
  Capture a = ConfocalCapture(2, 0.4, 2048, 0.002, 0.0);
  Capture b = a;
  b.time.includes_wall_legs = true;
  b.geometry.laser_origin = {0.0, 0.0, -1.0};
  b.geometry.sensor_origin = {0.0, 0.0, -1.0};
  ASSERT_TRUE(RenderTransients(plate, {}, &a, nullptr).ok());
  ASSERT_TRUE(RenderTransients(plate, {}, &b, nullptr).ok());
  for (int m = 0; m < 4; ++m) {
    const double legs = 2.0 * (a.geometry.laser_points[m] - Eigen::Vector3d(0, 0, -1)).norm();
    const int shift = static_cast<int>(std::round(legs / 0.002));
    const auto ha = a.histogram(m), hb = b.histogram(m);
    int fa = 0, fb = 0;
    while (ha[fa] == 0) ++fa;
    while (hb[fb] == 0) ++fb;
    EXPECT_NEAR(fb - fa, shift, 1);
    EXPECT_NEAR(Sum(ha), Sum(hb), 1e-3 * Sum(ha));
  }
}

TEST(Renderer, RejectsBadOptions) {
  RenderOptions o;
  o.size_tolerance = 0;
  Capture c = ConfocalCapture(2, 0.4, 16, 0.01);
  EXPECT_FALSE(RenderTransients(Square({0, 0, 0.5}, 0.1), o, &c, nullptr).ok());
  o = {};
  o.convolve_irf = true;  // no IRF anywhere
  EXPECT_FALSE(RenderTransients(Square({0, 0, 0.5}, 0.1), o, &c, nullptr).ok());
}

}  // namespace
}  // namespace umbra::sim
