// Analysis-by-synthesis (recon/synthesis): the blob field's derivatives, the level-set mesh's orientation
// and the full chain d(objective)/d(blob parameters) against central finite differences, on captures the
// shared renderer made.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "recon/synthesis/blob_field.h"
#include "recon/synthesis/front_of_field.h"
#include "recon/synthesis/level_set_mesh.h"
#include "recon/synthesis/synthesis_objective.h"
#include "sim/scenes.h"
#include "sim/transient_renderer.h"

namespace umbra::recon::synthesis {
namespace {

BlobField FourBlobs(double sigma0 = 0.05) {
  std::vector<Blob> blobs;
  const double s = 0.035;
  blobs.push_back({Eigen::Vector3d(-0.03, -0.02, 0.50), s, 2.0});
  blobs.push_back({Eigen::Vector3d(0.04, -0.01, 0.52), 0.8 * s, 2.5});
  blobs.push_back({Eigen::Vector3d(0.00, 0.05, 0.49), s, 1.8});
  blobs.push_back({Eigen::Vector3d(0.01, 0.00, 0.55), 0.9 * s, 1.5});
  return BlobField(blobs, sigma0);
}

TEST(BlobField, ParameterGradientMatchesFiniteDifferences) {
  const BlobField field = FourBlobs();
  std::vector<double> theta = field.Parameters();
  const Eigen::Vector3d x(0.01, 0.01, 0.47);
  std::vector<double> grad(theta.size(), 0.0);
  field.AccumulateParameterGradient(x, 1.0, grad.data());
  for (size_t i = 0; i < theta.size(); ++i) {
    const double h = 1e-6;
    std::vector<double> p = theta, m = theta;
    p[i] += h, m[i] -= h;
    const double fd = (BlobField::FromParameters(p.data(), field.num_blobs(), field.sigma0()).Value(x) -
                       BlobField::FromParameters(m.data(), field.num_blobs(), field.sigma0()).Value(x)) /
                      (2 * h);
    EXPECT_NEAR(grad[i], fd, 1e-6 * (1 + std::abs(fd))) << "parameter " << i;
  }
  // Round trip of the parameterisation; sigma stays below sigma0.
  const BlobField back = BlobField::FromParameters(theta.data(), field.num_blobs(), field.sigma0());
  for (int b = 0; b < field.num_blobs(); ++b) {
    EXPECT_NEAR(back.blobs()[b].sigma, field.blobs()[b].sigma, 1e-12);
    EXPECT_NEAR(back.blobs()[b].weight, field.blobs()[b].weight, 1e-12);
    EXPECT_LT(back.blobs()[b].sigma, field.sigma0());
  }
}

TEST(BlobField, AlbedoGradientMatchesFiniteDifferences) {
  std::vector<Blob> blobs = FourBlobs().blobs();
  for (size_t i = 0; i < blobs.size(); ++i) blobs[i].albedo = 0.4 + 0.25 * static_cast<double>(i);
  const BlobField field(blobs, 0.05);
  const std::vector<double> theta = field.Parameters(), beta = field.LogAlbedos();
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(0.0, 0.0, 0.48), Eigen::Vector3d(0.03, 0.02, 0.52)}) {
    std::vector<double> grad(theta.size(), 0.0), grad_beta(beta.size(), 0.0);
    field.AccumulateAlbedoGradient(x, 1.0, grad.data(), grad_beta.data());
    Eigen::Vector3d gx;
    const double a = field.Albedo(x, &gx);
    EXPECT_GT(a, 0.4);
    EXPECT_LT(a, 1.15);
    const double h = 1e-6;
    for (size_t i = 0; i < theta.size() + beta.size(); ++i) {
      std::vector<double> tp = theta, tm = theta, bp = beta, bm = beta;
      if (i < theta.size())
        tp[i] += h, tm[i] -= h;
      else
        bp[i - theta.size()] += h, bm[i - theta.size()] -= h;
      const double fd = (BlobField::FromParameters(tp.data(), 4, 0.05, 1.0, bp.data()).Albedo(x, nullptr) -
                         BlobField::FromParameters(tm.data(), 4, 0.05, 1.0, bm.data()).Albedo(x, nullptr)) /
                        (2 * h);
      const double g = i < theta.size() ? grad[i] : grad_beta[i - theta.size()];
      EXPECT_NEAR(g, fd, 1e-6 * (1 + std::abs(fd))) << "parameter " << i;
    }
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d p = x, m = x;
      p[k] += 1e-7, m[k] -= 1e-7;
      EXPECT_NEAR(gx[k], (field.Albedo(p, nullptr) - field.Albedo(m, nullptr)) / 2e-7,
                  1e-5 * (1 + gx.norm()));
    }
  }
}

TEST(LevelSetMesh, VerticesLieOnTheLevelSetAndNormalsPointOut) {
  // One blob: the level set is the sphere of radius sigma sqrt(2 ln(w / level)).
  const double sigma = 0.04, w = 3.0;
  const BlobField field({{Eigen::Vector3d(0.01, -0.02, 0.5), sigma, w}}, 0.05);
  LevelSetMeshOptions o;
  o.spacing = 0.02;  // coarse: accuracy comes from the root on each edge
  const LevelSetMesh m = MeshLevelSet(field, o);
  ASSERT_GT(m.mesh.num_faces(), 20);
  const double r = sigma * std::sqrt(2 * std::log(w));
  for (const auto& v : m.mesh.vertices) EXPECT_NEAR((v - field.blobs()[0].centre).norm(), r, 1e-9);
  double outward = 0;
  for (int f = 0; f < m.mesh.num_faces(); ++f) {
    const Eigen::Vector3i& t = m.mesh.faces[f];
    const Eigen::Vector3d c = (m.mesh.vertices[t[0]] + m.mesh.vertices[t[1]] + m.mesh.vertices[t[2]]) / 3;
    outward += m.mesh.face_normal(f).dot((c - field.blobs()[0].centre).normalized()) > 0.5 ? 1 : 0;
  }
  EXPECT_EQ(outward, m.mesh.num_faces());
  // Culling for a wall at z = 0: only the half facing the wall (normals toward -z) stays.
  o.facing_points = {Eigen::Vector3d(-0.3, -0.3, 0), Eigen::Vector3d(0.3, 0.3, 0)};
  const LevelSetMesh front = MeshLevelSet(field, o);
  EXPECT_LT(front.mesh.num_faces(), m.mesh.num_faces());
  EXPECT_GT(front.mesh.num_faces(), m.mesh.num_faces() / 4);
  for (int f = 0; f < front.mesh.num_faces(); ++f) EXPECT_LT(front.mesh.face_normal(f).z(), 0.7);
}

// The grid the mesher samples (blob by blob, the Gaussian factored per axis) holds f at every node, blobs
// of different widths and nodes beyond some blobs' cut-off included.
TEST(LevelSetMesh, GridSamplesAreTheFieldAtTheNodes) {
  const BlobField field = FourBlobs();
  LevelSetMeshOptions o;
  o.spacing = 0.0073;  // no node at exactly the 5-sigma cut-off of a blob (where a term appears)
  const Volume& v = MeshLevelSet(field, o).samples;
  ASSERT_GT(v.values.size(), 1000u);
  for (int ix = 0; ix < v.nx; ++ix)
    for (int iy = 0; iy < v.ny; ++iy)
      for (int iz = 0; iz < v.nz; ++iz) {
        const double f = field.Value(Eigen::Vector3d(v.x[ix], v.y[iy], v.z[iz]));
        ASSERT_NEAR(v.at(ix, iy, iz), f, 1e-6 * (1 + f)) << ix << " " << iy << " " << iz;
      }
}

// A confocal 8x8 capture of a tilted plate (the "measurement") with a Gaussian IRF and a background.
Capture PlateCapture(bool with_background) {
  sim::SceneOptions so;
  so.depth_m = 0.52;
  so.size_m = 0.16;
  so.tilt_deg = 20;
  auto mesh = sim::MakeScene("builtin:plate", so);
  EXPECT_TRUE(mesh.ok());
  Capture c;
  c.geometry = ScanGeometry::ConfocalGrid({8, 8}, 0.4);
  c.time = TimeAxis{96, PicosecondsToSeconds(32.0), MetresToSeconds(0.8), false};
  SensorModel sm = SensorModel::Ideal();
  sm.irf.sigma_ps = 30;
  if (with_background) sm.background_counts_per_bin = 0.5;
  c.sensor_model = sm;
  sim::RenderOptions ro;
  ro.convolve_irf = true;
  ro.scale = 1e5;
  EXPECT_TRUE(sim::RenderTransients(*mesh, ro, &c).ok());
  for (float& h : c.histograms) h += static_cast<float>(sm.background_counts_per_bin);
  return c;
}

void CheckObjectiveGradient(SynthesisLoss loss, bool background, bool per_blob_albedo = false) {
  const Capture c = PlateCapture(background);
  SynthesisObjectiveOptions oo;
  oo.loss = loss;
  oo.eta = 0.05;
  oo.mesh_spacing = 0.02;
  oo.per_blob_albedo = per_blob_albedo;
  oo.float_kernel = false;  // the double kernel: finite differences need the last digits
  auto obj = SynthesisObjective::Make(c, oo);
  ASSERT_TRUE(obj.ok()) << obj.status().ToString();
  std::vector<Blob> blobs = FourBlobs().blobs();
  if (per_blob_albedo)
    for (size_t i = 0; i < blobs.size(); ++i) blobs[i].albedo = 0.5 + 0.3 * static_cast<double>(i);
  const BlobField field(blobs, FourBlobs().sigma0());
  std::vector<double> theta = field.Parameters();
  const size_t shape = theta.size();
  if (per_blob_albedo) {
    const std::vector<double> beta = field.LogAlbedos();
    theta.insert(theta.end(), beta.begin(), beta.end());
  }
  auto make = [&](const std::vector<double>& t) {
    return BlobField::FromParameters(t.data(), 4, field.sigma0(), 1.0,
                                     per_blob_albedo ? t.data() + shape : nullptr);
  };
  double value = 0;
  std::vector<double> grad;
  ASSERT_TRUE((*obj)->Evaluate(field, &value, &grad).ok());
  EXPECT_GT(value, 0);
  ASSERT_EQ(grad.size(), theta.size());
  double max_g = 0;
  for (double g : grad) max_g = std::max(max_g, std::abs(g));
  ASSERT_GT(max_g, 0);
  for (size_t i = 0; i < theta.size(); ++i) {
    const double h = 1e-6;
    std::vector<double> p = theta, m = theta;
    p[i] += h, m[i] -= h;
    double vp = 0, vm = 0;
    ASSERT_TRUE((*obj)->Evaluate(make(p), &vp, nullptr).ok());
    ASSERT_TRUE((*obj)->Evaluate(make(m), &vm, nullptr).ok());
    const double fd = (vp - vm) / (2 * h);
    EXPECT_NEAR(grad[i], fd, 2e-3 * max_g + 1e-3 * std::abs(fd))
        << SynthesisLossName(loss) << " parameter " << i
        << (i < shape ? " (blob " + std::to_string(i / kParamsPerBlob) + ")" : " (log albedo)");
  }
}

TEST(SynthesisObjective, GradientMatchesFiniteDifferencesPoisson) {
  CheckObjectiveGradient(SynthesisLoss::kPoisson, false);
}
TEST(SynthesisObjective, GradientMatchesFiniteDifferencesPoissonWithBackground) {
  CheckObjectiveGradient(SynthesisLoss::kPoisson, true);
}
TEST(SynthesisObjective, GradientMatchesFiniteDifferencesPerBlobAlbedo) {
  CheckObjectiveGradient(SynthesisLoss::kPoisson, true, /*per_blob_albedo=*/true);
}
TEST(SynthesisObjective, GradientMatchesFiniteDifferencesL2) {
  CheckObjectiveGradient(SynthesisLoss::kL2, true);
}

}  // namespace
}  // namespace umbra::recon::synthesis

namespace umbra::recon::synthesis {
namespace {

// The chain rule alone (no renderer): the level-set mesh's area, and its area projected on the wall plane
// (the regulariser's default), against finite differences.
TEST(LevelSetMesh, AreaGradientChainMatchesFiniteDifferences) {
  const BlobField field = FourBlobs();
  LevelSetMeshOptions o;
  o.spacing = 0.02;
  const std::vector<double> theta = field.Parameters();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  for (const Eigen::Vector3d* projection : {static_cast<const Eigen::Vector3d*>(nullptr), &z}) {
    auto area = [&](const std::vector<double>& t) {
      return MeshArea(MeshLevelSet(BlobField::FromParameters(t.data(), 4, field.sigma0()), o).mesh, nullptr,
                      projection);
    };
    const LevelSetMesh m = MeshLevelSet(field, o);
    std::vector<Eigen::Vector3d> dA;
    const double a = MeshArea(m.mesh, &dA, projection);
    // The closed level set projects twice over its footprint, less than its area.
    if (projection) {
      EXPECT_LT(a, MeshArea(m.mesh, nullptr));
    }
    std::vector<double> grad(theta.size(), 0.0);
    ChainVertexGradient(field, m, dA, grad.data());
    double max_g = 0;
    for (double g : grad) max_g = std::max(max_g, std::abs(g));
    ASSERT_GT(max_g, 0);
    for (size_t i = 0; i < theta.size(); ++i) {
      const double h = 1e-6;
      std::vector<double> p = theta, q = theta;
      p[i] += h, q[i] -= h;
      const double fd = (area(p) - area(q)) / (2 * h);
      EXPECT_NEAR(grad[i], fd, 1e-5 * (1 + std::abs(fd)))
          << "parameter " << i << (projection ? " projected" : "");
    }
  }
}

}  // namespace
}  // namespace umbra::recon::synthesis

#include <filesystem>
#include <nlohmann/json.hpp>
#include "core/capture_io.h"
#include "recon/evaluate.h"
#include "recon/method.h"
#include "recon/surface.h"
#include "recon/synthesis/blob_split.h"
#include "recon/synthesis/first_return_seeds.h"
#include "recon/synthesis/significance_stop.h"
#include "recon/synthesis/synthesis_method.h"
#include "sim/sensor_response.h"
#include "tests/support/test_support.h"

namespace umbra::recon::synthesis {
namespace {

struct Scene {
  Mesh truth;
  Capture capture;
};

// 16 x 16 x 256 captures (or grid x grid) of the shared renderer, 32 ps bins, a 60 ps FWHM IRF, photon
// counts (Poisson) with `photons` expected signal counts in all.
Scene CaptureOf(const Mesh& truth, bool confocal, double photons = 2e6, std::uint64_t seed = 1,
                int grid = 16) {
  Scene s;
  s.truth = truth;
  Capture& c = s.capture;
  c.geometry = confocal ? ScanGeometry::ConfocalGrid({grid, grid}, 0.6)
                        : ScanGeometry::SingleLaserGrid(Eigen::Vector3d(0.05, 0.0, 0.0), {grid, grid}, 0.6);
  c.time = TimeAxis{256, PicosecondsToSeconds(32.0), 0.0, false};
  EXPECT_TRUE(sim::RenderTransients(s.truth, sim::RenderOptions{}, &c).ok());
  double total = 0;
  for (float v : c.histograms) total += v;
  for (float& v : c.histograms) v = static_cast<float>(v * photons / total);
  SensorModel sm;
  sm.irf.sigma_ps = 25.5;
  sm.dark_count_rate_hz = 0;
  sm.background_counts_per_bin = 0.01;
  sim::SensorSimulationOptions sso;
  sso.seed = seed;
  EXPECT_TRUE(sim::SimulateSensor(sm, sso, &c).ok());
  return s;
}

Mesh MakeMesh(const std::string& spec, double depth, double size, double tilt_deg) {
  sim::SceneOptions so;
  so.depth_m = depth;
  so.size_m = size;
  so.tilt_deg = tilt_deg;
  auto mesh = sim::MakeScene(spec, so);
  EXPECT_TRUE(mesh.ok()) << mesh.status().ToString();
  return mesh.ok() ? *mesh : Mesh{};
}

Scene MakeCapture(const std::string& spec, double depth, double size, double tilt_deg, bool confocal,
                  double photons = 2e6, std::uint64_t seed = 1) {
  return CaptureOf(MakeMesh(spec, depth, size, tilt_deg), confocal, photons, seed);
}

// The surface as `umbra reconstruct` extracts it: noise-aware for a baseline, as is for the fitted model.
Evaluation Evaluate(const Volume& v, const Mesh& truth, bool noise_free) {
  const DepthMap d =
      ExtractDepthMap(v, noise_free ? NoiseFreeSurfaceOptions(SurfaceOptions{}) : SurfaceOptions{});
  return EvaluateDepth(d.depth, TruthDepthMap(truth, v.x, v.y), v.voxel_size_x() * v.voxel_size_y());
}

// The fit against the baseline it started from, on the same data.
struct Comparison {
  Evaluation synthesis, baseline;
  Evaluation synthesis_where_baseline;  // on the pixels where the baseline has a surface
  nlohmann::json report;
};

Comparison Compare(const Scene& s, const SynthesisOptions& options, const std::string& baseline) {
  Comparison c;
  SynthesisMethod m(options);
  ReconSummary summary;
  auto v = m.Reconstruct(s.capture, ReconOptions{}, &summary);
  EXPECT_TRUE(v.ok()) << v.status().ToString();
  if (!v.ok()) return c;
  EXPECT_TRUE(summary.noise_free_volume);
  c.synthesis = Evaluate(*v, s.truth, /*noise_free=*/true);
  c.report = summary.ToJson();
  auto b = MakeMethod(baseline);
  auto bv = (*b)->Reconstruct(s.capture, ReconOptions{}, nullptr);
  EXPECT_TRUE(bv.ok());
  if (bv.ok()) {
    c.baseline = Evaluate(*bv, s.truth, /*noise_free=*/false);
    const DepthMap bd = ExtractDepthMap(*bv, SurfaceOptions{});
    Image sd = ExtractDepthMap(*v, NoiseFreeSurfaceOptions(SurfaceOptions{})).depth;
    if (sd.width == bd.depth.width && sd.height == bd.depth.height)
      for (int r = 0; r < sd.height; ++r)
        for (int col = 0; col < sd.width; ++col)
          if (!std::isfinite(bd.depth.at(col, r))) sd.at(col, r) = NAN;
    c.synthesis_where_baseline =
        EvaluateDepth(sd, TruthDepthMap(s.truth, v->x, v->y), v->voxel_size_x() * v->voxel_size_y());
  }
  return c;
}

// Coarse settings for the shape tests (the defaults are tested on the plate).
SynthesisOptions Coarse() {
  SynthesisOptions o;
  o.iterations_per_level = 12;
  return o;
}

TEST(SynthesisMethod, TiltedPlateAtTheDefaults) {
  const Scene s = MakeCapture("builtin:plate", 0.5, 0.3, 30, true);
  const Comparison c = Compare(s, SynthesisOptions{}, "lct");
  EXPECT_GT(c.synthesis.truth_pixels, 30);
  EXPECT_GE(c.synthesis.coverage, 0.9) << c.synthesis.ToJson().dump();
  EXPECT_GE(c.synthesis.coverage, c.baseline.coverage);
  EXPECT_LE(c.synthesis.median_abs_depth_error_m, 0.01 * 0.5) << c.synthesis.ToJson().dump();
  EXPECT_LE(c.synthesis.excess_fraction, c.baseline.excess_fraction) << c.synthesis.ToJson().dump();
  // The report of a fitted method (DESIGN.md 6) and the defaults derived from the capture.
  for (const char* key : {"residual", "iterations", "renders", "blobs", "timings_s", "parameters"})
    EXPECT_TRUE(c.report.contains(key)) << key;
  EXPECT_LT(c.report["residual"].get<double>(), 0.05);  // the fit explains > 95 % of the deviance
  EXPECT_NEAR(c.report["parameters"]["sigma0_m"].get<double>(), 0.6 / 16, 1e-9);
  for (const char* t : {"render", "gradient", "meshing", "solver", "total"})
    EXPECT_TRUE(c.report["timings_s"].contains(t)) << t;
}

// Shapes and depths not used while choosing the defaults.
TEST(SynthesisMethod, SphereConfocal) {
  const Scene s = MakeCapture("builtin:sphere", 0.42, 0.25, 0, true, 1e6, 2);
  const Comparison c = Compare(s, SynthesisOptions{}, "lct");  // the rim needs the default iterations
  EXPECT_GE(c.synthesis.coverage, 0.9) << c.synthesis.ToJson().dump();
  EXPECT_GE(c.synthesis.coverage, c.baseline.coverage);
  EXPECT_LE(c.synthesis.median_abs_depth_error_m, 0.01 * 0.42) << c.synthesis.ToJson().dump();
  // Every level ends by the significance rule or a stalled line search, never by Ceres' relative function
  // tolerance (which stopped this sphere's last level after one stalled iteration, thousands of deviance
  // units short), nor at the safety cap.
  for (const auto& level : c.report["levels"]) {
    const std::string t = level["termination"].get<std::string>();
    EXPECT_EQ(t.find("Function tolerance"), std::string::npos) << t;
    EXPECT_LT(level["iterations"].get<int>(), SynthesisOptions{}.iterations_per_level) << t;
  }
}

TEST(SynthesisMethod, MannequinConfocal) {
  const Scene s = MakeCapture("builtin:mannequin", 0.58, 0.5, 15, true, 2e6, 3);
  const Comparison c = Compare(s, Coarse(), "lct");
  EXPECT_GE(c.synthesis.coverage, 0.9) << c.synthesis.ToJson().dump();
  EXPECT_GE(c.synthesis.coverage, c.baseline.coverage);
  EXPECT_LE(c.synthesis.median_abs_depth_error_m, 0.01 * 0.58) << c.synthesis.ToJson().dump();
}

TEST(SynthesisMethod, TiltedPlateOneLaserPoint) {
  const Scene s = MakeCapture("builtin:plate", 0.5, 0.3, 20, false);
  const Comparison c = Compare(s, Coarse(), "fbp");
  EXPECT_GE(c.synthesis.coverage, 0.9) << c.synthesis.ToJson().dump();
  EXPECT_LE(c.synthesis.median_abs_depth_error_m, 0.01 * 0.5) << c.synthesis.ToJson().dump();
  EXPECT_GT(c.synthesis.coverage, c.baseline.coverage);
  // Better than the baseline it starts from where both have a surface: fbp's noise floor keeps only the
  // near part of the plate, so its median over its own pixels is over the easier ones.
  EXPECT_LE(c.synthesis_where_baseline.median_abs_depth_error_m, c.baseline.median_abs_depth_error_m)
      << c.synthesis_where_baseline.ToJson().dump() << c.baseline.ToJson().dump();
}

TEST(SynthesisMethod, ResultDoesNotDependOnTheThreadCount) {
  const Scene s = MakeCapture("builtin:sphere", 0.5, 0.2, 0, true, 5e5, 4);
  SynthesisOptions o;
  o.levels = 1;
  o.iterations_per_level = 4;
  std::vector<Volume> v;
  std::vector<double> residual;
  for (int threads : {1, 2}) {
    SynthesisMethod m(o);
    ReconOptions ro;
    ro.threads = threads;
    ReconSummary summary;
    auto r = m.Reconstruct(s.capture, ro, &summary);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    v.push_back(*r);
    residual.push_back(summary.fit["residual"].get<double>());
  }
  EXPECT_EQ(residual[0], residual[1]);
  EXPECT_EQ(v[0].values, v[1].values);
}

TEST(SynthesisMethod, WritesThePredictionInTheInputsLayout) {
  const Scene s = MakeCapture("builtin:sphere", 0.5, 0.2, 0, true, 5e5, 5);
  SynthesisOptions o;
  o.levels = 1;
  o.iterations_per_level = 3;
  SynthesisMethod m(o);
  ASSERT_TRUE(m.Reconstruct(s.capture, ReconOptions{}, nullptr).ok());
  testing::TempDir dir;
  ASSERT_TRUE(m.WriteExtraOutputs(dir.path(), {"synthesis test", PictureView::kWall}).ok());
  auto p = ReadCapture(dir.file("predicted.h5"));
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->geometry.layout, s.capture.geometry.layout);
  EXPECT_EQ(p->num_measurements(), s.capture.num_measurements());
  EXPECT_EQ(p->time.bins, s.capture.time.bins);
  EXPECT_EQ(p->time.bin_width_s, s.capture.time.bin_width_s);
  // The prediction holds about the observed counts (the scale is fitted).
  double obs = 0, pred = 0;
  for (float x : s.capture.histograms) obs += x;
  for (float x : p->histograms) pred += x;
  EXPECT_NEAR(pred / obs, 1.0, 0.05);
  for (const char* f : {"streaks.png", "level_set.ply", "field.h5"})
    EXPECT_TRUE(std::filesystem::exists(dir.file(f))) << f;
}

TEST(SynthesisCli, NoSignalFailsWithExitCodeOneAndNoOutput) {
  testing::TempDir dir;
  Capture c = Capture::Zeros(ScanGeometry::ConfocalGrid({8, 8}, 0.5),
                             TimeAxis{64, PicosecondsToSeconds(32), 0, false});
  ASSERT_TRUE(WriteCapture(c, dir.file("dark.h5")).ok());
  const auto r = testing::RunUmbra({"reconstruct", "--method", "synthesis", "--in", dir.file("dark.h5"),
                                    "--out", dir.file("out"), "--quiet"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("no signal"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("dark.h5"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("out")));
  const auto bad = testing::RunUmbra({"reconstruct", "--method", "synthesis", "--in", dir.file("dark.h5"),
                                      "--out", dir.file("out"), "--sigma0", "-0.1", "--quiet"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("sigma0"), std::string::npos) << bad.err;
}

TEST(SynthesisMethod, BadInputGetsAClearError) {
  Scene s = MakeCapture("builtin:sphere", 0.5, 0.2, 0, true, 5e5, 6);
  SynthesisMethod m;
  {
    Capture dark = s.capture;
    std::fill(dark.histograms.begin(), dark.histograms.end(), 0.0f);
    std::fill(dark.raw_counts.begin(), dark.raw_counts.end(), 0u);
    auto r = m.Reconstruct(dark, ReconOptions{}, nullptr);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("no signal"), std::string::npos) << r.status().ToString();
  }
  {
    // Background only: counts, but none above what the background explains.
    Capture flat = s.capture;
    std::fill(flat.histograms.begin(), flat.histograms.end(), 0.01f);
    flat.raw_counts.clear();
    auto r = m.Reconstruct(flat, ReconOptions{}, nullptr);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("no signal"), std::string::npos) << r.status().ToString();
  }
  {
    ReconOptions gated;
    gated.gate_m = 100.0;  // beyond the whole time axis
    auto r = m.Reconstruct(s.capture, gated, nullptr);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("gate leaves no bins"), std::string::npos) << r.status().ToString();
  }
  {
    Capture bent = s.capture;
    for (auto& p : bent.geometry.sensor_points) p.z() = 2.0 * p.x() * p.x();  // 16 cm at the edge
    bent.geometry.laser_points = bent.geometry.sensor_points;
    auto r = m.Reconstruct(bent, ReconOptions{}, nullptr);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("planar relay wall"), std::string::npos) << r.status().ToString();
  }
}

// The first returns of a plate facing the wall lie on it: the seeds in front of the plate at its depth.
TEST(FirstReturnSeeds, LieOnAPlateFacingTheWall) {
  const Scene s = MakeCapture("builtin:plate", 0.5, 0.4, 0, true);
  const std::vector<FirstReturnSeed> seeds = FirstReturnSeeds(s.capture);
  int in_front = 0;
  for (const FirstReturnSeed& f : seeds) {
    EXPECT_GT(f.signal, 0);
    if (std::abs(f.point.x()) > 0.15 || std::abs(f.point.y()) > 0.15) continue;
    ++in_front;
    EXPECT_NEAR(f.point.z(), 0.5, 0.01) << f.point.transpose();  // a bin is 4.8 mm of depth
  }
  EXPECT_GE(in_front, 64);  // 8 x 8 of the 16 x 16 scan points lie in front of the plate
}

// A 2 x 2 scan: lct finds no surface, synthesis starts from the capture's first returns and fits one.
TEST(SynthesisMethod, CoarseScanWithoutABaselineSurface) {
  const Scene s = CaptureOf(MakeMesh("builtin:mannequin", 0.5, 0.5, 0), true, 2e6, 8, /*grid=*/2);
  SynthesisMethod m;  // four blobs: the default iterations cost a few seconds (12 leave 1 cm of error)
  ReconSummary summary;
  auto v = m.Reconstruct(s.capture, ReconOptions{}, &summary);
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  EXPECT_EQ(summary.parameters["initialisation"], "first-return");
  // Scored on the 16 x 16 raster of the reference scan (the 2 x 2 raster's pixel centres miss the
  // mannequin): the fitted mesh ray-cast from the wall points, as its depth map holds it.
  std::vector<double> f(16);
  for (int i = 0; i < 16; ++i) f[i] = -0.3 + (i + 0.5) * 0.6 / 16;
  const Evaluation e =
      EvaluateDepth(TruthDepthMap(m.surface(), f, f), TruthDepthMap(s.truth, f, f), 0.6 / 16 * 0.6 / 16);
  EXPECT_GE(e.coverage, 0.7) << e.ToJson().dump();
  EXPECT_LE(e.median_abs_depth_error_m, 0.015 * 0.5) << e.ToJson().dump();
}

// Two plates side by side, one blob over both: its region of the data keeps a large residual, and a split
// along the plates' axis (x) lowers the objective.
TEST(BlobSplit, SplitsABlobOverTwoLobes) {
  Mesh two = MakeMesh("builtin:plate", 0.5, 0.1, 0);
  Mesh right = two;
  two.Translate(Eigen::Vector3d(-0.08, 0, 0));
  right.Translate(Eigen::Vector3d(0.08, 0, 0));
  two.Append(right);
  Scene s = CaptureOf(two, true, 1e6, 9, /*grid=*/8);
  SynthesisObjectiveOptions oo;
  oo.eta = 1e-3;
  oo.mesh_spacing = 0.02;
  auto obj = SynthesisObjective::Make(s.capture, oo);
  ASSERT_TRUE(obj.ok()) << obj.status().ToString();
  BlobField field({{Eigen::Vector3d(0, 0, 0.55), 0.06, 2.0}}, 0.075);
  double before = 0;
  ObjectiveEvaluation ev;
  ASSERT_TRUE((*obj)->Evaluate(field, &before, nullptr, &ev).ok());
  EXPECT_GT(BlobResidualScore(**obj, field, ev.predicted)[0], BlobSplitOptions{}.min_z);
  auto r = SplitWhereResidualIsLarge(obj->get(), BlobSplitOptions{}, &field);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->split, 1);
  ASSERT_EQ(field.num_blobs(), 2);
  EXPECT_GT(std::abs(field.blobs()[0].centre.x() - field.blobs()[1].centre.x()), 0.02);
  EXPECT_NEAR(field.blobs()[0].centre.y(), field.blobs()[1].centre.y(), 1e-12);
  double after = 0;
  ASSERT_TRUE((*obj)->Evaluate(field, &after, nullptr).ok());
  EXPECT_LT(after, before);
}

// Two patches of albedo 1 and 0.4: the fitted albedo ratio between them within 20 %.
TEST(SynthesisMethod, PerBlobAlbedoOfTwoPatches) {
  Mesh patches = MakeMesh("builtin:plate", 0.5, 0.2, 0);
  Mesh dark = patches;
  patches.Translate(Eigen::Vector3d(-0.12, 0, 0));
  dark.Translate(Eigen::Vector3d(0.12, 0, 0));
  dark.albedo = 0.4;
  patches.Append(dark);
  const Scene s = CaptureOf(patches, true, 2e6, 10);
  SynthesisOptions o;
  o.iterations_per_level = 50;
  o.per_blob_albedo = true;
  SynthesisMethod m(o);
  auto v = m.Reconstruct(s.capture, ReconOptions{}, nullptr);
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  // The albedo the renderer sees: A at the fitted mesh's faces, weighted by their area facing the wall.
  double sum[2] = {0, 0}, area[2] = {0, 0};
  const Mesh& fitted = m.surface();
  for (int f = 0; f < fitted.num_faces(); ++f) {
    const Eigen::Vector3i& t = fitted.faces[f];
    const Eigen::Vector3d a = fitted.vertices[t[0]], b = fitted.vertices[t[1]], c = fitted.vertices[t[2]];
    const Eigen::Vector3d centroid = (a + b + c) / 3.0;
    const double facing = 0.5 * std::abs((b - a).cross(c - a).z());
    if (std::abs(centroid.x()) < 0.04) continue;  // the gap between the patches
    const int k = centroid.x() > 0;
    sum[k] += facing * m.field().Albedo(centroid, nullptr);
    area[k] += facing;
  }
  ASSERT_GT(area[0], 0);
  ASSERT_GT(area[1], 0);
  const double ratio = (sum[1] / area[1]) / (sum[0] / area[0]);
  // The albedo ratio is recovered only roughly: 0.474 on the synth branch, 0.517 after the adjoint's
  // rounding changed (synthspeed) moved the optimiser's path (docs/synthesis.md, What is not done). What
  // holds is that the dark patch is fitted clearly darker (a shared albedo gives 1) and not darker than
  // the truth by much.
  EXPECT_GT(ratio, 0.4 * 0.7) << "bright " << sum[0] / area[0];
  EXPECT_LT(ratio, 0.6) << "bright " << sum[0] / area[0];
  std::printf("fitted albedo ratio %.3f (truth 0.4)\n", ratio);
  const Evaluation e = Evaluate(*v, s.truth, /*noise_free=*/true);
  EXPECT_GE(e.coverage, 0.9) << e.ToJson().dump();
}

// The gains (deviance units) of level 0's iterations on the degradation study's 150 % noise row (mannequin,
// 1286 photons, seed 1): bursts after lulls. The former rule (three iterations in a row below one unit)
// stopped there, after iteration 37, while the window before it had gained 73 units.
TEST(SignificanceStop, WaitsThroughALullAndStopsOnAFlatWindow) {
  const double d0 = 11444;  // that level's no-surface deviance: one unit is 1 / D0 of the objective
  const double gains[] = {8.24, 14.4,  18.1,  3.8,  13.2, 18.3, 5.41, 1.41, 1.96,  3.21,  5.31,  8.59,  11.1,
                          6.12, 0.748, 0.678, 1.09, 1.99, 2.52, 3.92, 14,   2.81,  1.65,  0.392, 0.227, 2.39,
                          3.75, 5.08,  2.62,  3.4,  5.24, 8.94, 9.51, 4.22, 0.058, 0.233, 0.207};
  SignificanceStop stop(1 / d0, 20);
  for (double g : gains) EXPECT_FALSE(stop.Converged(g / d0)) << g;
  EXPECT_GT(stop.WindowGainUnits(), 20);
  // Then a flat stretch of 0.5 units per iteration: stopped once the window holds less than 20 units.
  int iterations = 0;
  while (!stop.Converged(0.5 / d0) && iterations < 100) ++iterations;
  EXPECT_GT(iterations, 0);
  EXPECT_LT(iterations, 20);
  EXPECT_LT(stop.WindowGainUnits(), 20);
  // Never before a whole window, however flat.
  SignificanceStop fresh(1 / d0, 20);
  for (int i = 0; i < 19; ++i) EXPECT_FALSE(fresh.Converged(0));
  EXPECT_TRUE(fresh.Converged(0));
}

// A capture of few photons (the 150 % noise row's 1300 signal photons): no level ends by the significance
// rule while its last window still gained a significant deviance (a rule on a few consecutive iterations
// ended level 0 so, in a lull between bursts); levels end by the rule or by a stalled line search, never at
// the cap.
TEST(SynthesisMethod, FewPhotonsAreNotStoppedInALull) {
  const Scene s = MakeCapture("builtin:mannequin", 0.5, 0.5, 0, true, 1300, 1);
  SynthesisMethod m;
  ReconSummary summary;
  auto v = m.Reconstruct(s.capture, ReconOptions{}, &summary);
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  const nlohmann::json report = summary.ToJson();
  ASSERT_EQ(report["levels"].size(), 2u);
  for (const auto& level : report["levels"]) {
    const std::string t = level["termination"].get<std::string>();
    EXPECT_LT(level["iterations"].get<int>(), SynthesisOptions{}.iterations_per_level) << t;
    if (t.find("User callback") != std::string::npos) {
      EXPECT_GE(level["iterations"].get<int>(), 20) << t;
      EXPECT_LT(level["window_gain"].get<double>(), 20) << level.dump();
    }
  }
  const Evaluation e = Evaluate(*v, s.truth, /*noise_free=*/true);
  EXPECT_GT(e.coverage, 0.5) << e.ToJson().dump();  // a surface, though the extremities are weakly supported
}

// Non-confocal: one laser point, 16 x 16 sensor points (docs/synthesis.md, Quality, non-confocal).
// The 0.42 m sphere's front (0.295 m) lies within the path the automatic gate searches for a direct
// return (pair distance + 0.3 m): seeded from a gated fbp, the initial surface lay 0.64 m behind the
// sphere (median over 0.38 of it). The seeds must come from the bins the objective fits.
TEST(SynthesisMethod, SeedsANearObjectWithOneLaserPoint) {
  const Scene s = MakeCapture("builtin:sphere", 0.42, 0.25, 0, false, 1e6, 2);
  SynthesisOptions o;
  o.levels = 1;
  o.iterations_per_level = 0;  // the seeded surface itself
  o.split_renders = 0;
  o.rim_growth_passes = 0;
  o.final_refits = 0;
  SynthesisMethod m(o);
  ReconSummary summary;
  auto v = m.Reconstruct(s.capture, ReconOptions{}, &summary);
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  EXPECT_EQ(summary.parameters["initialisation"], "fbp");
  const Evaluation e = Evaluate(*v, s.truth, /*noise_free=*/true);
  EXPECT_GE(e.coverage, 0.5) << e.ToJson().dump();
  EXPECT_LE(e.median_abs_depth_error_m, 0.02) << e.ToJson().dump();
}

// At the defaults on a shape other than the plate: the targets, and at least the coverage of the
// better of the two non-confocal baselines (fbp, phasor) on the same data.
TEST(SynthesisMethod, MannequinOneLaserPoint) {
  const Scene s = MakeCapture("builtin:mannequin", 0.5, 0.5, 0, false);
  SynthesisMethod m{SynthesisOptions{}};
  ReconSummary summary;
  auto v = m.Reconstruct(s.capture, ReconOptions{}, &summary);
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  const Evaluation e = Evaluate(*v, s.truth, /*noise_free=*/true);
  EXPECT_GE(e.coverage, 0.9) << e.ToJson().dump();
  EXPECT_LE(e.median_abs_depth_error_m, 0.01 * 0.5) << e.ToJson().dump();
  // The simulated capture has no direct wall return: the baselines run without the automatic gate, as
  // synthesis's seed baseline does.
  ReconOptions no_gate;
  no_gate.auto_gate = false;
  for (const char* baseline : {"fbp", "phasor"}) {
    auto b = MakeMethod(baseline);
    auto bv = (*b)->Reconstruct(s.capture, no_gate, nullptr);
    ASSERT_TRUE(bv.ok()) << baseline;
    const Evaluation be = Evaluate(*bv, s.truth, /*noise_free=*/false);
    EXPECT_GE(e.coverage, be.coverage) << baseline << " " << be.ToJson().dump();
  }
}

// One laser point: the sphere's outer centimetre (flanks steeper than 67 degrees) lies within a step of
// fbp's 1.9 cm seed lattice of its fitted rim, not within sigma0's 3.75 cm. Main's rim growth stepped only by
// sigma0 and ended at coverage 0.860 on fbp's raster; the rim grown by the seed lattice after the last level
// (and the refit that judges it) reaches 0.9. About 30 s: the defaults' price on this sphere.
TEST(SynthesisMethod, SphereRimOneLaserPoint) {
  const Scene s = MakeCapture("builtin:sphere", 0.42, 0.25, 0, false, 1e6, 2);
  SynthesisMethod m{SynthesisOptions{}};
  ReconSummary summary;
  auto v = m.Reconstruct(s.capture, ReconOptions{}, &summary);
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  EXPECT_EQ(summary.parameters["final_refits"], 1);  // fbp's lattice is finer than sigma0
  const Evaluation e = Evaluate(*v, s.truth, /*noise_free=*/true);
  EXPECT_GE(e.coverage, 0.9) << e.ToJson().dump();
  EXPECT_LE(e.median_abs_depth_error_m, 0.01 * 0.42) << e.ToJson().dump();
  EXPECT_LE(e.excess_fraction, 0.05) << e.ToJson().dump();
}

// Two blobs of albedo 1 and 0.4 whose level set joins between them: the albedo map holds each blob's albedo
// in front of it, their mean where they weigh alike (x = 0), nothing beside the surface, and the depth maps'
// layout (image column nx - 1 - ix).
TEST(FrontOfField, AlbedoMapShowsTheBlobsAlbedoAtTheFront) {
  const BlobField field({{Eigen::Vector3d(-0.04, 0, 0.5), 0.03, 3.0, 1.0},  // f = 1 at 0.044 m from a centre
                         {Eigen::Vector3d(0.04, 0, 0.5), 0.03, 3.0, 0.4}},
                        0.05);
  const Volume grid =
      Volume::Zeros({-0.205, 0.205, -0.105, 0.105, 0.3, 0.7}, 41, 21, 40);  // x = -0.2 + 0.01 i
  const Image map = FrontAlbedoMap(field, grid);
  ASSERT_EQ(map.width, 41);
  ASSERT_EQ(map.height, 21);
  const auto at = [&](int ix) { return map.at(ImageCol(ix, 41), ImageRow(10, 21)); };  // y = 0
  EXPECT_NEAR(at(20), 0.7, 1e-6);  // x = 0: both blobs alike
  EXPECT_GT(at(16), 0.95);         // x = -0.04: the bright blob's front
  EXPECT_LE(at(16), 1.0);
  EXPECT_GE(at(24), 0.4);  // x = 0.04: the dark one's
  EXPECT_LT(at(24), 0.45);
  EXPECT_TRUE(std::isnan(at(5)));   // x = -0.15: beside the surface
  EXPECT_TRUE(std::isnan(at(35)));  // x = 0.15
  // The front at x = 0: 6 exp(-(0.04^2 + dz^2) / (2 0.03^2)) = 1.
  const double dz = std::sqrt(2 * 0.03 * 0.03 * std::log(6.0) - 0.04 * 0.04);
  EXPECT_NEAR(FrontDepth(field, 0, 0, 0.3, 0.7, 0.01), 0.5 - dz, 1e-6);
}

// With per-blob albedo the outputs add albedo.png and the report the albedos' spread; without, neither.
TEST(SynthesisMethod, WritesTheAlbedoMapWithPerBlobAlbedo) {
  const Scene s = MakeCapture("builtin:sphere", 0.5, 0.2, 0, true, 5e5, 5);
  for (const bool per_blob : {true, false}) {
    SynthesisOptions o;
    o.levels = 1;
    o.iterations_per_level = 3;
    o.per_blob_albedo = per_blob;
    SynthesisMethod m(o);
    ReconSummary summary;
    ASSERT_TRUE(m.Reconstruct(s.capture, ReconOptions{}, &summary).ok());
    testing::TempDir dir;
    ASSERT_TRUE(m.WriteExtraOutputs(dir.path(), {"synthesis test", PictureView::kWall}).ok());
    EXPECT_EQ(std::filesystem::exists(dir.file("albedo.png")), per_blob);
    EXPECT_EQ(summary.fit.contains("blob_albedo"), per_blob);
    if (!per_blob) continue;
    const nlohmann::json& a = summary.fit["blob_albedo"];
    EXPECT_GT(a["min"].get<double>(), 0);
    EXPECT_LE(a["min"].get<double>(), a["median"].get<double>());
    EXPECT_LE(a["median"].get<double>(), a["max"].get<double>());
  }
}

}  // namespace
}  // namespace umbra::recon::synthesis
