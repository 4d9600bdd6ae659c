// Reconstruction with no options on captures like real ones: a strong direct wall return with the SPAD's
// exponential tail, ambient background and Poisson noise (rendered by sim/transient_renderer, detected by
// sim/sensor_simulation), and no sensor model in the file. Every method must find the direct return, gate
// it, choose its depth window and keep the surface on the object, not on the noise.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>

#include "core/median.h"
#include "recon/internal/lct.h"
#include "recon/method.h"
#include "recon/preprocess.h"
#include "recon/surface.h"
#include "recon/time_profile.h"
#include "sim/scenes.h"
#include "sim/sensor_response.h"
#include "sim/transient_renderer.h"

namespace umbra::recon {
namespace {

constexpr double kBinPs = 32.0;
const double kBinPath = SecondsToMetres(PicosecondsToSeconds(kBinPs));  // 9.6 mm of path, 4.8 mm of depth
constexpr double kDepth = 0.5, kPlate = 0.3;
constexpr double kAxisStart = -0.1;  // the axis starts 0.1 m of path before the wall, as a real capture's

// The noise-free render of the 0.3 m plate at 0.5 m from `geometry`, its axis starting at `axis_start` m.
Capture PlateRender(ScanGeometry geometry, double axis_start) {
  sim::SceneOptions so;
  so.depth_m = kDepth;
  so.size_m = kPlate;
  auto mesh = sim::MakeScene("builtin:plate", so);
  EXPECT_TRUE(mesh.ok());
  Capture c;
  c.geometry = std::move(geometry);
  c.time = TimeAxis::FromPath(192, kBinPath, axis_start, false);
  EXPECT_TRUE(sim::RenderTransients(*mesh, sim::RenderOptions{}, &c).ok());
  return c;
}

// A 0.3 m plate at 0.5 m, 32x32 confocal over 0.6 m. Its brightest bin gets `signal_peak` photons; each
// point's direct return (at its wall-leg time: path 0 once the legs are removed) `direct` photons; then the
// sensor: EMG IRF (25 ps jitter, 150 ps diffusion tail), background, dark counts, Poisson.
Capture NoisyCapture(double signal_peak, double direct, double background, std::uint64_t seed,
                     ScanGeometry geometry = ScanGeometry::ConfocalGrid({32, 32}, 0.6)) {
  Capture c = PlateRender(std::move(geometry), kAxisStart);
  const float peak = *std::max_element(c.histograms.begin(), c.histograms.end());
  for (int m = 0; m < c.num_measurements(); ++m) {
    std::span<float> h = c.histogram(m);
    for (int t = 0; t < c.time.bins; ++t) h[t] *= static_cast<float>(signal_peak / peak);
    // Light from the laser spot l seen at the sensor spot s along the wall: path |l - s| (0 confocal).
    const MeasurementPair pr = c.geometry.pair(m);
    const double wall = (c.geometry.laser_points[pr.laser] - c.geometry.sensor_points[pr.sensor]).norm();
    h[c.time.BinOfPath(wall)] += static_cast<float>(direct);
  }
  SensorModel model;
  model.irf.model = IrfModel::kEmg;
  model.irf.sigma_ps = 25.0;
  model.irf.tau_ps = 150.0;
  model.background_counts_per_bin = background;
  sim::SensorSimulationOptions sso;
  sso.seed = seed;
  EXPECT_TRUE(sim::SimulateSensor(model, sso, &c).ok());
  c.sensor_model.reset();  // like an LCT .mat: nothing known about the detector
  return c;
}

const Capture& StrongDirectReturn() {
  static const Capture c = NoisyCapture(/*signal_peak=*/30, /*direct=*/3e4, /*background=*/0.3, 1);
  return c;
}

struct SurfaceStats {
  double central_depth = -1;  // median over |x|, |y| < 0.1
  double on_plate = 0;        // fraction of columns inside |x|, |y| < 0.12 with a surface
  double off_plate = 0;       // fraction of columns with max(|x|, |y|) > 0.22 with a surface
};

SurfaceStats Stats(const Volume& v) {
  const DepthMap d = ExtractDepthMap(v, SurfaceOptions{});
  std::vector<double> z;
  int in = 0, in_hit = 0, out = 0, out_hit = 0;
  for (int ix = 0; ix < v.nx; ++ix)
    for (int iy = 0; iy < v.ny; ++iy) {
      const float zz = d.depth.at(ImageCol(ix, v.nx), ImageRow(iy, v.ny));
      const double r = std::max(std::abs(v.x[ix]), std::abs(v.y[iy]));
      if (r < 0.1 && !std::isnan(zz)) z.push_back(zz);
      if (r < 0.12) ++in, in_hit += !std::isnan(zz);
      if (r > 0.22) ++out, out_hit += !std::isnan(zz);
    }
  SurfaceStats s;
  if (!z.empty()) s.central_depth = Median(z);
  s.on_plate = in ? static_cast<double>(in_hit) / in : 0;
  s.off_plate = out ? static_cast<double>(out_hit) / out : 0;
  return s;
}

TEST(TimeProfile, FindsTheDirectReturnItsTailAndTheSignal) {
  const Capture& c = StrongDirectReturn();
  auto prep = Prepare(c, ReconOptions{});
  ASSERT_TRUE(prep.ok()) << prep.status().ToString();
  const TimeProfile& p = prep->profile;
  ASSERT_TRUE(p.direct_found);
  // The direct return peaks at path 0 plus the IRF's mode delay (EMG: about 2 cm of path here), the gate
  // ends after its tail and before the plate's first light at path 2 x 0.5 m.
  EXPECT_NEAR(kAxisStart + (p.direct_peak_bin + 0.5) * kBinPath, 0.02, 1.5 * kBinPath);
  const double gate_end = kAxisStart + p.gate_end_bin * kBinPath;
  EXPECT_GT(gate_end, 0.15);  // the 150 ps tail: 1e4 photons fall to the background in about 0.4 m
  EXPECT_LT(gate_end, 2 * kDepth - 0.05);
  ASSERT_TRUE(p.signal_found);
  EXPECT_NEAR(kAxisStart + p.signal_first_bin * kBinPath, 2 * kDepth, 0.06);
  // The sum over the scan peaks later: points off the plate's centre see it at longer paths.
  EXPECT_NEAR(kAxisStart + (p.signal_peak_bin + 0.5) * kBinPath, 2 * kDepth + 0.05, 0.05);
  EXPECT_NEAR(p.floor_per_bin / c.num_measurements(), 0.3, 0.05);
  EXPECT_NEAR(p.noise_per_bin, std::sqrt(0.3), 0.1);  // Poisson at the background
  double z0 = 0, z1 = 0;
  ASSERT_TRUE(p.DepthRange(prep->time, &z0, &z1));
  EXPECT_LT(z0, kDepth);
  EXPECT_GT(z0, kDepth - 0.1);
  EXPECT_GT(z1, kDepth);
  EXPECT_LT(z1, 0.72);  // tighter than the axis (path 1.74 m)
  // Everything before the gate is zero now, the rest is untouched.
  EXPECT_EQ(prep->used["gate"], "auto");
  for (int m = 0; m < prep->num_measurements(); m += 97) {
    const int end = p.gate_end_bins[m];
    EXPECT_NEAR(end, p.gate_end_bin, p.box_bins);
    for (int t = 0; t < end; ++t) ASSERT_EQ(prep->histogram(m)[t], 0.0f);
  }
  // --gate overrides; --no-auto-gate keeps the direct return.
  ReconOptions manual;
  manual.gate_m = 0.5;
  auto pm = Prepare(c, manual);
  ASSERT_TRUE(pm.ok());
  EXPECT_EQ(pm->used["gate"], "manual");
  EXPECT_EQ(pm->profile.gate_end_bin, c.time.BinOfPath(0.5));
  ReconOptions off;
  off.auto_gate = false;
  auto po = Prepare(c, off);
  ASSERT_TRUE(po.ok());
  EXPECT_EQ(po->used["gate"], "none");
  EXPECT_GT(po->histogram(0)[c.time.BinOfPath(0.0)], 1000.0f);
}

TEST(TimeProfile, NothingIsGatedWithoutADirectReturn) {
  const Capture c = NoisyCapture(30, /*direct=*/0, 0.3, 2);
  auto prep = Prepare(c, ReconOptions{});
  ASSERT_TRUE(prep.ok());
  EXPECT_FALSE(prep->profile.direct_found);
  EXPECT_EQ(prep->used["gate"], "none");
  EXPECT_TRUE(prep->profile.signal_found);
}

TEST(LctSnr, FollowsTheMeasuredNoise) {
  // More photons over the same background: a higher measured SNR; the default snr follows it.
  auto snr_of = [](const Capture& c) {
    auto prep = Prepare(c, ReconOptions{});
    EXPECT_TRUE(prep.ok());
    return LctSnrFromCapture(*prep);
  };
  const double weak = snr_of(NoisyCapture(3, 3e3, 0.3, 3));
  const double strong = snr_of(StrongDirectReturn());
  EXPECT_GT(strong, 2 * weak) << weak << " " << strong;
  EXPECT_GT(weak, 0.01);
}

class NoFlags : public ::testing::TestWithParam<std::string> {};

TEST_P(NoFlags, PutTheSurfaceOnThePlateNotOnTheWallOrTheNoise) {
  auto method = MakeMethod(GetParam());
  ASSERT_TRUE(method.ok());
  ReconSummary summary;
  auto vol = (*method)->Reconstruct(StrongDirectReturn(), ReconOptions{}, &summary);
  ASSERT_TRUE(vol.ok()) << vol.status().ToString();
  EXPECT_EQ(summary.used["gate"], "auto");
  const SurfaceStats s = Stats(*vol);
  // The IRF's mode delay (the direct return's, which should be at path 0) may move the plate by up to half
  // of it (fk's |.|^2 of the migrated amplitude peaks earlier than the others).
  const double delay = summary.used["time_profile"]["direct_return"]["peak_path_m"].get<double>();
  EXPECT_NEAR(delay, 0.02, 0.015);
  const double tolerance = 1.5 * 0.5 * kBinPath;
  EXPECT_GT(s.central_depth, kDepth - tolerance) << GetParam();
  EXPECT_LT(s.central_depth, kDepth + 0.5 * delay + tolerance) << GetParam();
  EXPECT_GE(s.on_plate, 0.9) << GetParam();
  EXPECT_LE(s.off_plate, 0.1) << GetParam();
  // The depth window: around the plate, not the whole time axis.
  EXPECT_GT(vol->z.front(), 0.35);
  EXPECT_LT(vol->z.back(), 0.75);
}

INSTANTIATE_TEST_SUITE_P(Recon, NoFlags, ::testing::Values("bp", "fbp", "lct", "fk", "phasor"));

TEST(NoFlags, NonConfocalPairsGateEachDirectReturnAtItsWallDistance) {
  // One laser spot, a 24x24 sensor grid: the direct returns spread over |l - s| = 0..0.4 m of path.
  static const Capture c = NoisyCapture(
      30, 3e4, 0.3, 4, ScanGeometry::SingleLaserGrid(Eigen::Vector3d(0.05, 0, 0), {24, 24}, 0.6));
  for (const std::string name : {"bp", "phasor", "fk"}) {
    auto method = MakeMethod(name);
    ASSERT_TRUE(method.ok());
    ReconOptions o;
    if (name != "fk") o.voxels = 40;
    ReconSummary summary;
    auto vol = (*method)->Reconstruct(c, o, &summary);
    ASSERT_TRUE(vol.ok()) << name << ": " << vol.status().ToString();
    EXPECT_EQ(summary.used["gate"], "auto") << name;
    const double gate = summary.used["gate_m"].get<double>();
    EXPECT_GT(gate, 0.45) << name;  // beyond the farthest direct return and its tail
    EXPECT_LT(gate, 2 * kDepth) << name;
    const SurfaceStats s = Stats(*vol);
    EXPECT_NEAR(s.central_depth, kDepth, 0.02) << name;
    EXPECT_GE(s.on_plate, 0.7) << name;
    EXPECT_LE(s.off_plate, 0.2) << name;
  }
}

// Galvo-like pairs on a wall that is flat or bumpy: laser i of a 32x32 grid over 0.6 m with sensor i 0.1 m
// beside it, every point lifted off z = 0 by a sine bump of `amplitude` (the sensor's in antiphase), so a
// pair's path changes by up to 2 x amplitude (4 cm, 4.2 bins, for 2 cm): the real galvo wall is within 3 cm
// of its plane.
ScanGeometry SlightlyBumpyWall(double amplitude) {
  ScanGeometry g = ScanGeometry::ConfocalGrid({32, 32}, 0.6);
  g.layout = ScanLayout::kPairList;
  g.sensor_grid = g.laser_grid;
  g.sensor_points = g.laser_points;
  g.sensor_normals = g.laser_normals;
  const double k = 2 * std::numbers::pi / 0.6;
  for (size_t i = 0; i < g.laser_points.size(); ++i) {
    Eigen::Vector3d& l = g.laser_points[i];
    Eigen::Vector3d& s = g.sensor_points[i];
    s.x() += 0.1;
    l.z() = amplitude * std::sin(k * l.x()) * std::cos(k * l.y());
    s.z() = -amplitude * std::sin(k * s.x()) * std::cos(k * s.y());
  }
  return g;
}

// The index of each cube column's brightest bin.
std::vector<int> PeakBins(const ConfocalCube& cube) {
  std::vector<int> peaks;
  for (int ix = 0; ix < cube.nx; ++ix)
    for (int iy = 0; iy < cube.ny; ++iy) {
      const float* col = cube.column(ix, iy);
      peaks.push_back(static_cast<int>(std::max_element(col, col + cube.bins) - col));
    }
  return peaks;
}

TEST(NearlyPlanarWall, MidpointCubeMatchesTheFlatWallsAfterTheHeightCorrection) {
  // Noise-free renders of the same plate seen from the flat and the bumpy wall.
  auto render = [](double amplitude) { return PlateRender(SlightlyBumpyWall(amplitude), 0.0); };
  ReconOptions o;
  o.auto_gate = false;
  auto flat = Prepare(render(0.0), o);
  auto bumpy = Prepare(render(0.02), o);
  ASSERT_TRUE(flat.ok() && bumpy.ok());
  auto flat_cube = ToConfocalCube(*flat, false);
  auto bumpy_cube = ToConfocalCube(*bumpy, false);
  ASSERT_TRUE(flat_cube.ok() && bumpy_cube.ok()) << bumpy_cube.status().ToString();
  EXPECT_TRUE(bumpy_cube->used["wall_heights"]["corrected_to_first_order"].get<bool>());
  EXPECT_NEAR(bumpy_cube->used["wall_heights"]["max_abs_height_m"].get<double>(), 0.02, 0.001);
  EXPECT_NEAR(bumpy_cube->used["wall_heights"]["tolerance_m"].get<double>(), 3.414 * kBinPath, 1e-3);
  // Columns over the plate: uncorrected, the bumps would move their peaks by up to 4.2 bins.
  const std::vector<int> a = PeakBins(*flat_cube), b = PeakBins(*bumpy_cube);
  ASSERT_EQ(a.size(), b.size());
  int compared = 0, worst = 0;
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i] == 0) continue;  // nothing there
    ++compared;
    worst = std::max(worst, std::abs(a[i] - b[i]));
    sum += std::abs(a[i] - b[i]);
  }
  ASSERT_GT(compared, 100);
  EXPECT_LE(worst, 1);
  EXPECT_LT(sum / compared, 0.3);
}

TEST(NearlyPlanarWall, LctAndFkFindThePlateAsOnAFlatWall) {
  // With the direct returns, background and sensor noise; no options.
  for (const std::string name : {"lct", "fk"}) {
    SurfaceStats stats[2];
    for (int bumpy = 0; bumpy < 2; ++bumpy) {
      const Capture c = NoisyCapture(30, 3e4, 0.3, 5, SlightlyBumpyWall(bumpy ? 0.02 : 0.0));
      auto method = MakeMethod(name);
      ASSERT_TRUE(method.ok());
      ReconSummary summary;
      auto vol = (*method)->Reconstruct(c, ReconOptions{}, &summary);
      ASSERT_TRUE(vol.ok()) << name << ": " << vol.status().ToString();
      EXPECT_EQ(summary.used["cube"]["wall_heights"]["corrected_to_first_order"].get<bool>(), bumpy == 1);
      stats[bumpy] = Stats(*vol);
    }
    EXPECT_NEAR(stats[1].central_depth, stats[0].central_depth, 0.5 * kBinPath) << name;
    EXPECT_NEAR(stats[1].central_depth, kDepth, 0.02) << name;
    EXPECT_GE(stats[1].on_plate, stats[0].on_plate - 0.1) << name;
    EXPECT_LE(stats[1].off_plate, stats[0].off_plate + 0.1) << name;
  }
}

TEST(NearlyPlanarWall, BeyondTheToleranceLctSaysSo) {
  Capture c = Capture::Zeros(SlightlyBumpyWall(0.05), TimeAxis::FromPath(192, kBinPath, 0.0, false));
  c.histogram(0)[100] = 1.0f;
  auto method = MakeMethod("lct");
  ASSERT_TRUE(method.ok());
  auto vol = (*method)->Reconstruct(c, ReconOptions{}, nullptr);
  ASSERT_FALSE(vol.ok());
  EXPECT_NE(vol.status().message().find("a wall point is 0.050 m off it"), std::string::npos)
      << vol.status().ToString();
}

TEST(NoFlags, WithoutTheAutoGateBackprojectionFindsTheWall) {
  // What the defaults replace: the direct return is the brightest thing in the volume.
  auto method = MakeMethod("bp");
  ASSERT_TRUE(method.ok());
  ReconOptions o;
  o.auto_gate = false;
  auto vol = (*method)->Reconstruct(StrongDirectReturn(), o, nullptr);
  ASSERT_TRUE(vol.ok());
  EXPECT_LT(Stats(*vol).central_depth, 0.1);
}

TEST(Surface, NoiseFloorDropsColumnsWithNothingThere) {
  // A plane of value 1 at z index 20 over the left half, noise in [0, 0.6) growing with depth everywhere:
  // the relative threshold keeps noise columns, the noise floor does not.
  Volume v = Volume::Zeros(Bounds{-0.5, 0.5, -0.5, 0.5, 0.0, 1.0}, 32, 32, 64);
  std::uint32_t state = 12345;
  auto uniform = [&] {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) / 16777216.0f;
  };
  for (int ix = 0; ix < v.nx; ++ix)
    for (int iy = 0; iy < v.ny; ++iy)
      for (int iz = 0; iz < v.nz; ++iz) v.at(ix, iy, iz) = 0.6f * uniform() * (iz + 1) / v.nz;
  for (int ix = 0; ix < v.nx / 2; ++ix)
    for (int iy = 0; iy < v.ny; ++iy) v.at(ix, iy, 20) = 1.0f;
  SurfaceOptions off;  // the relative threshold alone
  off.noise_sigmas = 0;
  off.min_neighbours = 0;
  const DepthMap plain = ExtractDepthMap(v, off);
  SurfaceOptions neighbours_only = off;
  neighbours_only.min_neighbours = 3;
  const DepthMap continuous = ExtractDepthMap(v, neighbours_only);
  const DepthMap aware = ExtractDepthMap(v, SurfaceOptions{});
  int plain_noise = 0, aware_noise = 0, aware_plane = 0, continuous_noise = 0;
  for (int ix = 0; ix < v.nx; ++ix)
    for (int iy = 0; iy < v.ny; ++iy) {
      const bool plane = ix < v.nx / 2;
      const float zp = plain.depth.at(ImageCol(ix, v.nx), ImageRow(iy, v.ny));
      const float za = aware.depth.at(ImageCol(ix, v.nx), ImageRow(iy, v.ny));
      const float zc = continuous.depth.at(ImageCol(ix, v.nx), ImageRow(iy, v.ny));
      if (!plane)
        plain_noise += !std::isnan(zp), aware_noise += !std::isnan(za), continuous_noise += !std::isnan(zc);
      if (plane && !std::isnan(za)) aware_plane += std::abs(za - v.z[20]) < 0.5 * v.voxel_size_z();
    }
  EXPECT_GT(plain_noise, 400);  // of 512
  // Noise columns at random depths rarely have 3 neighbours within 2 cm: most go without the floor too.
  EXPECT_LT(continuous_noise, plain_noise / 2);
  EXPECT_EQ(continuous.isolated, plain_noise - continuous_noise);
  EXPECT_EQ(aware_noise, 0);
  EXPECT_EQ(aware_plane, 512);  // the plane fills half of its slice: its own floor stays below it
  EXPECT_EQ(aware.below_noise, 512);
  ASSERT_EQ(aware.noise_floor.size(), 64u);
}

}  // namespace
}  // namespace umbra::recon
