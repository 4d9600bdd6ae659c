// Analysis-by-synthesis on simulated 16 x 16 x 256 captures (issue 10): wall time at the default settings,
// renders per second inside the loop, where the time goes (render, gradient, meshing, solver), and the
// quality against the ground truth beside the baselines on the same data (lct; non-confocal: fbp, which
// synthesis starts from, and phasor).
// --glossy: the scene is Blinn-Phong with specular weight KS (shininess 50) and synthesis renders with the
// same BRDF; --path-traced: the data come from the path tracer with up to BOUNCES bounces (interreflections
// the model lacks); --albedo scales the scene's albedo. --nonconfocal: one laser point at (0.05, 0) with the
// 16 x 16 sensor grid; --lasers NXxNY: every laser point of an NX x NY grid over the wall's middle 0.3 m with
// every sensor point (non-confocal, NX NY times the measurements).
//   synthesis_bench [--scene builtin:plate|builtin:sphere|builtin:mannequin|PLY] [--depth M] [--size M]
//                   [--tilt DEG] [--nonconfocal | --lasers NXxNY] [--photons N | --rel-noise R] [--seed S]
//                   [--threads N]
//                   [--levels L] [--final-refits N] [--iterations N] [--sigma0 M] [--eta E] [--grow-passes N]
//                   [--true-area]
//                   [--split-renders N] [--per-blob-albedo] [--init lct|fbp|first-return]
//                   [--score-grid N]  (also score both on an N x N raster: lct resampled, the fitted mesh)
//                   [--l2] [--grid N] [--bins N]
//                   [--glossy KS] [--albedo A] [--path-traced BOUNCES]
//                   [--masks]  (print the coverage maps: depth error in mm, o missed, + excess)
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "bench/cpu_seconds.h"
#include "recon/evaluate.h"
#include "recon/method.h"
#include "recon/surface.h"
#include "recon/synthesis/synthesis_method.h"
#include "sim/path_tracer.h"
#include "sim/scenes.h"
#include "sim/sensor_response.h"
#include "sim/transient_renderer.h"

namespace {

using namespace umbra;

using bench::CpuSeconds;

// The surface as `umbra reconstruct` extracts it: noise-aware for a baseline, as is for a fitted model's
// noise-free volume (ReconSummary::noise_free_volume).
recon::Evaluation Evaluate(const Volume& v, const Mesh& truth, bool noise_free) {
  const recon::SurfaceOptions so;
  const recon::DepthMap d = recon::ExtractDepthMap(v, noise_free ? recon::NoiseFreeSurfaceOptions(so) : so);
  return recon::EvaluateDepth(d.depth, recon::TruthDepthMap(truth, v.x, v.y),
                              v.voxel_size_x() * v.voxel_size_y());
}

// The coverage map seen from the wall (column 0 at the largest x): '#' surface where the truth has it
// (with the depth error in mm when --masks), 'o' truth missed, '+' excess, '.' neither.
void PrintMask(const Image& recon_depth, const Image& truth_depth) {
  for (int r = 0; r < truth_depth.height; ++r) {
    std::printf("    ");
    for (int c = 0; c < truth_depth.width; ++c) {
      const bool t = std::isfinite(truth_depth.at(c, r)), s = std::isfinite(recon_depth.at(c, r));
      if (t && s)
        std::printf(" %3.0f", std::min(999.0, 1e3 * std::abs(recon_depth.at(c, r) - truth_depth.at(c, r))));
      else
        std::printf("   %c", t ? 'o' : s ? '+' : '.');
    }
    std::printf("\n");
  }
}

void Print(const char* name, const recon::Evaluation& e, double seconds, double depth) {
  std::printf("%-10s coverage %.3f  median |dz| %.2f mm (%.2f %% of %.2f m)  excess %.2f  time %.2f s\n",
              name, e.coverage, 1e3 * e.median_abs_depth_error_m, 100 * e.median_abs_depth_error_m / depth,
              depth, e.excess_fraction, seconds);
}

// `coarse` (on the pixel centres cx, cy) resampled to the pixel centres fx, fy, nearest neighbour.
Image Resample(const Image& coarse, const std::vector<double>& cx, const std::vector<double>& cy,
               const std::vector<double>& fx, const std::vector<double>& fy) {
  auto nearest = [](const std::vector<double>& c, double v) {
    return static_cast<int>(
        std::min_element(c.begin(), c.end(),
                         [v](double a, double b) { return std::abs(a - v) < std::abs(b - v); }) -
        c.begin());
  };
  const int nx = static_cast<int>(fx.size()), ny = static_cast<int>(fy.size());
  Image fine = Image::Zeros(nx, ny);
  for (int ix = 0; ix < nx; ++ix)
    for (int iy = 0; iy < ny; ++iy)
      fine.at(recon::ImageCol(ix, nx), recon::ImageRow(iy, ny)) =
          coarse.at(recon::ImageCol(nearest(cx, fx[ix]), static_cast<int>(cx.size())),
                    recon::ImageRow(nearest(cy, fy[iy]), static_cast<int>(cy.size())));
  return fine;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene = "builtin:plate";
  double depth = 0.5, size = 0.3, tilt = 0, photons = 2e6, rel_noise = 0;
  bool confocal = true, masks = false;
  int threads = 0, grid = 16, bins = 256, score_grid = 0;
  GridSize lasers{1, 1};  // more than one: a laser grid with every sensor point
  std::uint64_t seed = 1;
  recon::synthesis::SynthesisOptions so;
  sim::SceneOptions sc;
  int path_traced_bounces = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--scene")
      scene = next();
    else if (a == "--depth")
      depth = std::atof(next());
    else if (a == "--size")
      size = std::atof(next());
    else if (a == "--tilt")
      tilt = std::atof(next());
    else if (a == "--glossy") {
      sc.material.brdf = BrdfModel::kBlinnPhong;
      sc.material.specular = std::atof(next());
      so.material = sc.material;
    } else if (a == "--albedo")
      sc.albedo = std::atof(next());
    else if (a == "--path-traced")
      path_traced_bounces = std::atoi(next());
    else if (a == "--masks")
      masks = true;
    else if (a == "--nonconfocal")
      confocal = false;
    else if (a == "--lasers") {
      const char* v = next();
      if (std::sscanf(v, "%dx%d", &lasers.nx, &lasers.ny) != 2 || lasers.nx < 1 || lasers.ny < 1) {
        std::fprintf(stderr, "--lasers %s: expected NXxNY, e.g. 2x2\n", v);
        return 2;
      }
      confocal = false;
    } else if (a == "--photons")
      photons = std::atof(next());
    else if (a == "--rel-noise")
      rel_noise = std::atof(next());
    else if (a == "--seed")
      seed = std::strtoull(next(), nullptr, 10);
    else if (a == "--threads")
      threads = std::atoi(next());
    else if (a == "--levels")
      so.levels = std::atoi(next());
    else if (a == "--final-refits")
      so.final_refits = std::atoi(next());
    else if (a == "--iterations")
      so.iterations_per_level = std::atoi(next());
    else if (a == "--true-area")
      so.projected_area = false;
    else if (a == "--grow-passes")
      so.rim_growth_passes = std::atoi(next());
    else if (a == "--split-renders")
      so.split_renders = std::atoi(next());
    else if (a == "--per-blob-albedo")
      so.per_blob_albedo = true;
    else if (a == "--sigma0")
      so.sigma0_m = std::atof(next());
    else if (a == "--eta")
      so.eta = std::atof(next());
    else if (a == "--init")
      so.initialisation = next();
    else if (a == "--init-threshold")
      so.init_threshold = std::atof(next());
    else if (a == "--l2")
      so.loss = recon::synthesis::SynthesisLoss::kL2;
    else if (a == "--grid")
      grid = std::atoi(next());
    else if (a == "--bins")
      bins = std::atoi(next());
    else if (a == "--score-grid")
      score_grid = std::atoi(next());
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  sc.depth_m = depth;
  sc.size_m = size;
  sc.tilt_deg = tilt;
  auto mesh = sim::MakeScene(scene, sc);
  if (!mesh.ok()) {
    std::fprintf(stderr, "%s\n", mesh.status().ToString().c_str());
    return 1;
  }
  Capture c;
  const bool laser_grid = lasers.count() > 1;
  c.geometry = confocal ? ScanGeometry::ConfocalGrid({grid, grid}, 0.6)
               : laser_grid
                   ? ScanGeometry::LaserSensorGrids(lasers, 0.3, {grid, grid}, 0.6)
                   : ScanGeometry::SingleLaserGrid(Eigen::Vector3d(0.05, 0.0, 0.0), {grid, grid}, 0.6);
  c.time = TimeAxis{bins, PicosecondsToSeconds(32.0 * 256 / bins), 0.0, false};
  sim::RenderOptions ro;
  ro.threads = threads;
  sim::PathTracerOptions pto;
  pto.max_bounces = path_traced_bounces;
  pto.samples_per_laser_point = 1 << 16;
  pto.threads = threads;
  pto.seed = seed;
  if (Status st = path_traced_bounces > 0 ? sim::PathTraceTransients(*mesh, pto, &c)
                                          : sim::RenderTransients(*mesh, ro, &c);
      !st.ok()) {
    std::fprintf(stderr, "%s\n", st.ToString().c_str());
    return 1;
  }
  double total = 0, sq = 0;
  for (float v : c.histograms) total += v, sq += static_cast<double>(v) * v;
  // Relative L2 noise of Poisson counts lambda = k h: sqrt(sum lambda) / |lambda| = sqrt(sum h / k) / |h|.
  if (rel_noise > 0) photons = total * total / (rel_noise * rel_noise * sq);
  for (float& v : c.histograms) v = static_cast<float>(v * photons / total);
  const double noise = std::sqrt(photons / (sq * photons * photons / (total * total)));
  SensorModel sm;
  sm.dark_count_rate_hz = 0;
  sm.background_counts_per_bin = 0.01;
  sim::SensorSimulationOptions sso;
  sso.seed = seed;
  if (Status st = sim::SimulateSensor(sm, sso, &c); !st.ok()) return 1;

  recon::ReconOptions opt;
  opt.threads = threads;
  // The renderer makes no direct wall return, so the baselines' automatic gate has nothing to find: with
  // one laser it would gate an object's front nearer than about 0.37 m as if it were one.
  opt.auto_gate = false;
  std::string model = sc.material.brdf == BrdfModel::kBlinnPhong
                          ? "Blinn-Phong ks " + std::to_string(sc.material.specular).substr(0, 4)
                          : "Lambertian";
  if (path_traced_bounces > 0) model += ", path traced (" + std::to_string(path_traced_bounces) + " bounces)";
  const std::string layout = confocal ? "confocal"
                             : laser_grid
                                 ? std::to_string(lasers.nx) + "x" + std::to_string(lasers.ny) + " lasers"
                                 : "one laser";
  std::printf(
      "%s at %.2f m, %.2f m, tilt %.0f deg, albedo %.2f, %s, %s %dx%dx%d, %.3g photons (relative L2 noise "
      "%.3f), %d threads\n",
      scene.c_str(), depth, size, tilt, sc.albedo, model.c_str(), layout.c_str(), grid, grid, bins, photons,
      noise, threads > 0 ? threads : omp_get_max_threads());
  const char* base = confocal ? "lct" : "fbp";
  auto bm = recon::MakeMethod(base);
  recon::ReconSummary bs;
  auto bv = (*bm)->Reconstruct(c, opt, &bs);
  if (!bv.ok()) return 1;
  Print(base, Evaluate(*bv, *mesh, bs.noise_free_volume), bs.total_s(), depth);
  const Image truth_depth = recon::TruthDepthMap(*mesh, bv->x, bv->y);
  auto depth_map = [](const Volume& v, bool noise_free) {
    const recon::SurfaceOptions so;
    return recon::ExtractDepthMap(v, noise_free ? recon::NoiseFreeSurfaceOptions(so) : so).depth;
  };
  if (masks) PrintMask(depth_map(*bv, bs.noise_free_volume), truth_depth);
  if (!confocal) {
    // The other baseline for non-confocal data, phasor fields by direct summation over the pairs (on its
    // own raster; synthesis is compared with the better of the two).
    auto pm = recon::MakeMethod("phasor");
    recon::ReconSummary ps;
    auto pv = (*pm)->Reconstruct(c, opt, &ps);
    if (!pv.ok()) return 1;
    Print("phasor", Evaluate(*pv, *mesh, ps.noise_free_volume), ps.total_s(), depth);
    if (masks) PrintMask(depth_map(*pv, ps.noise_free_volume), recon::TruthDepthMap(*mesh, pv->x, pv->y));
  }

  recon::synthesis::SynthesisMethod m(so);
  recon::ReconSummary s;
  const double cpu0 = CpuSeconds();
  auto v = m.Reconstruct(c, opt, &s);
  const double cpu = CpuSeconds() - cpu0;
  if (!v.ok()) {
    std::fprintf(stderr, "synthesis: %s\n", v.status().ToString().c_str());
    return 1;
  }
  Print("synthesis", Evaluate(*v, *mesh, s.noise_free_volume), s.total_s(), depth);
  if (masks) PrintMask(depth_map(*v, s.noise_free_volume), truth_depth);
  {
    // The fitted mesh itself ray-cast from the wall points: a check of the depth map volume.h5 gives.
    const Image md = recon::TruthDepthMap(m.surface(), v->x, v->y);
    Print("  mesh",
          recon::EvaluateDepth(md, recon::TruthDepthMap(*mesh, v->x, v->y),
                               v->voxel_size_x() * v->voxel_size_y()),
          0, depth);
  }
  if (score_grid > 0) {
    // Both scored on a score_grid^2 raster over the wall: lct's depth map resampled (nearest neighbour),
    // synthesis's fitted mesh ray-cast from the wall points (what its depth map holds).
    std::vector<double> f(score_grid);
    for (int i = 0; i < score_grid; ++i) f[i] = -0.3 + (i + 0.5) * 0.6 / score_grid;
    const Image truth = recon::TruthDepthMap(*mesh, f, f);
    const double area = (0.6 / score_grid) * (0.6 / score_grid);
    const std::string b = std::string(base) + "@" + std::to_string(score_grid);
    const std::string n = "synthesis@" + std::to_string(score_grid);
    Print(
        b.c_str(),
        recon::EvaluateDepth(Resample(depth_map(*bv, bs.noise_free_volume), bv->x, bv->y, f, f), truth, area),
        0, depth);
    Print(n.c_str(), recon::EvaluateDepth(recon::TruthDepthMap(m.surface(), f, f), truth, area), 0, depth);
  }
  const auto j = s.ToJson();
  std::printf(
      "  blobs %d  triangles %d  iterations %d  renders %d + gradients %d  renders/s %.1f  "
      "contributions/s %.3g  residual %.4f\n",
      j["blobs"].get<int>(), j["triangles"].get<int>(), j["iterations"].get<int>(), j["renders"].get<int>(),
      j["gradients"].get<int>(), j["renders_per_s"].get<double>(), j["contributions_per_s"].get<double>(),
      j["residual"].get<double>());
  // eta is the noise floor of the residual (bins with counts / D0): residual / eta near 1 is a fit that
  // leaves only noise.
  const double eta = j["parameters"]["eta"].get<double>();
  std::printf("  sigma0 %.4f m  eta %.3g  residual / eta %.2f\n", j["parameters"]["sigma0_m"].get<double>(),
              eta, j["residual"].get<double>() / eta);
  if (so.per_blob_albedo) {
    std::vector<double> a;
    for (const auto& b : m.field().blobs()) a.push_back(b.albedo);
    std::sort(a.begin(), a.end());
    std::printf("  blob albedo (relative) min %.3f  median %.3f  max %.3f\n", a.front(), a[a.size() / 2],
                a.back());
  }
  std::printf("  wall %.2f s, CPU %.2f s (target: 120 s wall on 2 cores)\n", s.total_s(), cpu);
  std::printf("  time split:");
  for (const auto& [stage, sec] : s.timings_s) std::printf(" %s %.2f s", stage.c_str(), sec);
  std::printf("\n");
  for (const auto& l : j["levels"])
    std::printf(
        "  level %d%s: downsample %d, spacing %.4f m, blobs %d (-%d +%d, rim +%d, split %d), %d iterations, "
        "cost %.4f -> "
        "%.4f, last 20 iterations gained %.1f deviance units, "
        "%.2f s (%s)\n",
        l["level"].get<int>(), l["refit"].get<bool>() ? " (refit)" : "", l["time_downsample"].get<int>(),
        l["mesh_spacing_m"].get<double>(), l["blobs"].get<int>(), l["pruned"].get<int>(),
        l["added"].get<int>(), l["grown"].get<int>(), l["split"].get<int>(), l["iterations"].get<int>(),
        l["cost_initial"].get<double>(), l["cost_final"].get<double>(), l["window_gain"].get<double>(),
        l["seconds"].get<double>(), l["termination"].get<std::string>().c_str());
  return 0;
}
