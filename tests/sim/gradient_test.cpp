#include <gtest/gtest.h>

#include <random>

#include "sim/scenes.h"
#include "sim/transient_renderer.h"
#include "tests/sim/sim_test_util.h"

namespace umbra::sim {
namespace {

// L(H) = sum_i w_i H_i for fixed random weights: dL/dH = w.
struct GradientCase {
  Mesh mesh;
  Capture capture;
  RenderOptions options;
  std::vector<float> weights;

  double Loss(const Mesh& m) {
    TransientRenderer r(options);
    Capture c = capture;
    EXPECT_TRUE(r.Render(m, &c).ok());
    double loss = 0.0;
    for (size_t i = 0; i < weights.size(); ++i) loss += double(weights[i]) * c.histograms[i];
    return loss;
  }
};

GradientCase MakeCase(const Material& material) {
  GradientCase g;
  g.mesh = RefineMesh(testing::Square({0.03, -0.02, 0.45}, 0.2, 25.0), 0.12);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.01, 0.01);
  for (auto& v : g.mesh.vertices) v += Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng));
  g.mesh.material = material;
  g.capture = Capture::Zeros(ScanGeometry::LaserSensorGrids({2, 2}, 0.5, {2, 2}, 0.4),
                             TimeAxis::FromPath(160, 0.005, 0.6, false));
  Irf irf;
  irf.sigma_ps = 30;
  g.options.convolve_irf = true;
  g.options.irf = irf;
  g.options.float_kernel = false;
  g.options.scale = 3.0;
  std::uniform_real_distribution<float> w(-1.0f, 1.0f);
  g.weights.resize(g.capture.histograms.size());
  for (float& x : g.weights) x = w(rng);
  return g;
}

void CheckVertexGradient(GradientCase& g) {
  TransientRenderer r(g.options);
  std::vector<Eigen::Vector3d> grad;
  std::vector<double> grad_albedo;
  ASSERT_TRUE(r.RenderWithGradient(g.mesh, g.capture, g.weights, &grad, &grad_albedo).ok());
  ASSERT_EQ(grad.size(), g.mesh.vertices.size());
  double scale = 0.0;
  for (const auto& v : grad) scale = std::max(scale, v.cwiseAbs().maxCoeff());
  ASSERT_GT(scale, 0.0);
  const double h = 1e-5;
  for (int v = 0; v < g.mesh.num_vertices(); ++v)
    for (int k = 0; k < 3; ++k) {
      Mesh plus = g.mesh, minus = g.mesh;
      plus.vertices[v][k] += h;
      minus.vertices[v][k] -= h;
      const double fd = (g.Loss(plus) - g.Loss(minus)) / (2 * h);
      EXPECT_NEAR(grad[v][k], fd, 2e-3 * scale) << "vertex " << v << " axis " << k;
    }
}

TEST(RendererGradient, LambertianVertexGradientMatchesFiniteDifferences) {
  GradientCase g = MakeCase(Material{});
  CheckVertexGradient(g);
}

TEST(RendererGradient, GlossyVertexGradientMatchesFiniteDifferences) {
  Material m;
  m.brdf = BrdfModel::kBlinnPhong;
  m.specular = 0.5;
  m.shininess = 20;
  GradientCase g = MakeCase(m);
  CheckVertexGradient(g);
  m.brdf = BrdfModel::kGgx;
  m.roughness = 0.4;
  GradientCase g2 = MakeCase(m);
  CheckVertexGradient(g2);
}

TEST(RendererGradient, HandDerivedLambertianGradientMatchesDualNumbers) {
  // A vanishing glossy lobe takes the dual-number path; a Lambertian surface the hand-derived one.
  GradientCase lambertian = MakeCase(Material{});
  Material almost;
  almost.brdf = BrdfModel::kBlinnPhong;
  almost.specular = 1e-12;
  GradientCase dual = MakeCase(almost);
  std::vector<Eigen::Vector3d> a, b;
  ASSERT_TRUE(TransientRenderer(lambertian.options)
                  .RenderWithGradient(lambertian.mesh, lambertian.capture, lambertian.weights, &a, nullptr)
                  .ok());
  ASSERT_TRUE(TransientRenderer(dual.options)
                  .RenderWithGradient(dual.mesh, dual.capture, dual.weights, &b, nullptr)
                  .ok());
  double scale = 0.0;
  for (const auto& v : a) scale = std::max(scale, v.cwiseAbs().maxCoeff());
  ASSERT_GT(scale, 0.0);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_LT((a[i] - b[i]).norm(), 1e-8 * scale) << "vertex " << i;
}

// The vectorised hand-written adjoint against the per-pair dual-number kernel: pair and confocal scans,
// visibility, per-vertex albedo, and elements wide enough in bins to take the generic fallback.
TEST(RendererGradient, FastAdjointMatchesTheDualNumberKernel) {
  for (int variant = 0; variant < 3; ++variant) {
    GradientCase g = MakeCase(Material{});
    g.mesh.vertex_albedo.assign(g.mesh.num_vertices(), 0.5);
    for (size_t i = 0; i < g.mesh.vertex_albedo.size(); ++i) g.mesh.vertex_albedo[i] += 0.01 * (i % 7);
    if (variant == 1) {  // confocal, with self-occlusion
      g.capture =
          Capture::Zeros(ScanGeometry::ConfocalGrid({3, 3}, 0.5), TimeAxis::FromPath(160, 0.005, 0.6, false));
      g.options.visibility = true;
    }
    if (variant == 2) {  // coarse elements, fine bins: path ranges of up to ~20 bins
      g.capture = Capture::Zeros(ScanGeometry::LaserSensorGrids({2, 2}, 0.5, {2, 2}, 0.4),
                                 TimeAxis::FromPath(800, 0.001, 0.6, false));
      g.options.max_subdivision_level = 0;
    }
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> w(-1.0f, 1.0f);
    g.weights.resize(g.capture.histograms.size());
    for (float& x : g.weights) x = w(rng);
    RenderOptions reference = g.options;
    reference.fast_adjoint = false;
    std::vector<Eigen::Vector3d> a, b;
    std::vector<double> aa, ba;
    ASSERT_TRUE(TransientRenderer(g.options).RenderWithGradient(g.mesh, g.capture, g.weights, &a, &aa).ok());
    ASSERT_TRUE(TransientRenderer(reference).RenderWithGradient(g.mesh, g.capture, g.weights, &b, &ba).ok());
    double scale = 0.0, ascale = 0.0;
    for (const auto& v : b) scale = std::max(scale, v.cwiseAbs().maxCoeff());
    for (double v : ba) ascale = std::max(ascale, std::abs(v));
    ASSERT_GT(scale, 0.0);
    ASSERT_GT(ascale, 0.0);
    for (size_t i = 0; i < a.size(); ++i)
      EXPECT_LT((a[i] - b[i]).norm(), 1e-6 * scale) << "variant " << variant << " vertex " << i;
    for (size_t i = 0; i < aa.size(); ++i)
      EXPECT_NEAR(aa[i], ba[i], 1e-6 * ascale) << "variant " << variant << " albedo " << i;
  }
}

TEST(RendererGradient, AlbedoGradientPerFacePerVertexAndGlobal) {
  GradientCase g = MakeCase(Material{});
  TransientRenderer r(g.options);
  // Global albedo: L is linear in it, so dL/drho = L / rho.
  std::vector<double> ga;
  ASSERT_TRUE(r.RenderWithGradient(g.mesh, g.capture, g.weights, nullptr, &ga).ok());
  ASSERT_EQ(ga.size(), 1u);
  EXPECT_NEAR(ga[0], g.Loss(g.mesh) / g.mesh.albedo, 1e-5 * std::abs(ga[0]));  // float histograms
  // Per face and per vertex: compare with finite differences.
  for (int mode = 0; mode < 2; ++mode) {
    Mesh m = g.mesh;
    if (mode == 0)
      m.face_albedo.assign(m.num_faces(), 0.6);
    else
      m.vertex_albedo.assign(m.num_vertices(), 0.6);
    ASSERT_TRUE(r.RenderWithGradient(m, g.capture, g.weights, nullptr, &ga).ok());
    const size_t n = mode == 0 ? m.face_albedo.size() : m.vertex_albedo.size();
    ASSERT_EQ(ga.size(), n);
    double largest = 0.0;
    for (double v : ga) largest = std::max(largest, std::abs(v));
    for (size_t i = 0; i < n; ++i) {
      Mesh p = m;
      (mode == 0 ? p.face_albedo : p.vertex_albedo)[i] += 0.1;
      const double fd = (g.Loss(p) - g.Loss(m)) / 0.1;
      EXPECT_NEAR(ga[i], fd, 1e-4 * largest) << "mode " << mode << " entry " << i;
    }
  }
}

TEST(RendererGradient, RejectsAWronglySizedAdjoint) {
  GradientCase g = MakeCase(Material{});
  TransientRenderer r(g.options);
  std::vector<Eigen::Vector3d> grad;
  EXPECT_FALSE(r.RenderWithGradient(g.mesh, g.capture, std::vector<float>(3), &grad, nullptr).ok());
}

}  // namespace
}  // namespace umbra::sim
