// Unit tests of the reconstruction building blocks: preprocessing, the LCT resampling operator, FFT plan
// reuse, the fbp filter, depth extraction and meshes, and the evaluation metrics.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "recon/backprojection.h"
#include "recon/evaluate.h"
#include "recon/fft.h"
#include "recon/lct.h"
#include "recon/method.h"
#include "recon/phasor.h"
#include "recon/preprocess.h"
#include "recon/surface.h"

namespace umbra::recon {
namespace {

TEST(Preprocess, ShiftHistogramMovesLaterAndInterpolates) {
  const std::vector<float> in = {0, 1, 0, 0, 0};
  std::vector<float> out(5);
  ShiftHistogram(in.data(), 5, 2.0, out.data());
  EXPECT_FLOAT_EQ(out[3], 1.0f);
  ShiftHistogram(in.data(), 5, -0.5, out.data());
  EXPECT_FLOAT_EQ(out[0], 0.5f);
  EXPECT_FLOAT_EQ(out[1], 0.5f);
}

Capture OnePeakCapture(double path_m, bool wall_legs) {
  const double bin_m = 0.01;
  Capture c =
      Capture::Zeros(ScanGeometry::ConfocalGrid({4, 4}, 0.4), TimeAxis::FromPath(400, bin_m, 0.0, wall_legs));
  c.geometry.laser_origin = c.geometry.sensor_origin = Eigen::Vector3d(0, 0, -1.0);
  for (int m = 0; m < c.num_measurements(); ++m) {
    double p = path_m;
    if (wall_legs) {
      const auto pr = c.geometry.pair(m);
      p += (c.geometry.laser_points[pr.laser] - c.geometry.laser_origin).norm() +
           (c.geometry.sensor_points[pr.sensor] - c.geometry.sensor_origin).norm();
    }
    c.histogram(m)[c.time.BinOfPath(p)] = 10.0f;
  }
  return c;
}

TEST(Preprocess, WallLegsAreRemovedPerMeasurement) {
  const Capture c = OnePeakCapture(1.005, /*wall_legs=*/true);
  auto p = Prepare(c, ReconOptions{});
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_FALSE(p->time.includes_wall_legs);
  EXPECT_TRUE(p->used["wall_legs_removed"].get<bool>());
  for (int m = 0; m < p->num_measurements(); ++m) {
    const float* h = p->histogram(m);
    double sum = 0, mean = 0;
    for (int t = 0; t < p->time.bins; ++t) sum += h[t], mean += h[t] * p->time.bin_centre_m(t);
    EXPECT_NEAR(mean / sum, 1.005, 0.011) << "measurement " << m;
  }
}

TEST(Preprocess, SensorModelBackgroundDownsampleAndGate) {
  Capture c = OnePeakCapture(1.005, false);
  SensorModel sm = SensorModel::Ideal();
  sm.background_counts_per_bin = 2.0;
  c.sensor_model = sm;
  for (float& v : c.histograms) v += 2.0f;
  ReconOptions o;
  o.downsample = 2;
  o.gate_m = 0.5;
  auto p = Prepare(c, o);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->time.bins, 200);
  EXPECT_NEAR(p->time.bin_width_m(), 0.02, 1e-12);
  EXPECT_TRUE(p->used["sensor_model"]["applied"].get<bool>());
  const float* h = p->histogram(0);
  EXPECT_NEAR(h[50], 10.0f, 1e-3);  // the peak, background removed (2 bins summed)
  EXPECT_NEAR(h[120], 0.0f, 1e-3);  // background removed
  EXPECT_EQ(p->used["gated_bins"].get<int>(), 25);
  o.use_sensor_model = false;
  auto raw = Prepare(c, o);
  ASSERT_TRUE(raw.ok());
  EXPECT_NEAR(raw->histogram(0)[120], 4.0f, 1e-4);
}

TEST(Preprocess, ConfocalCubeAndMidpointApproximation) {
  const Capture c = OnePeakCapture(1.005, false);
  auto p = Prepare(c, ReconOptions{});
  ASSERT_TRUE(p.ok());
  auto cube = ToConfocalCube(*p, /*bins_pow2=*/true);
  ASSERT_TRUE(cube.ok()) << cube.status().ToString();
  EXPECT_EQ(cube->bins, 512);
  EXPECT_EQ(cube->nx, 4);
  EXPECT_NEAR(cube->dx, 0.1, 1e-12);
  EXPECT_NEAR(cube->x0, -0.15, 1e-12);

  // Non-confocal: one laser point at the centre; a point straight below midpoint m at depth z has path
  // d = 2 sqrt(z^2 + h^2) (h = |l - s| / 2) and must land at confocal path 2 z.
  const double z = 0.5, bin = 0.005;
  Capture nc = Capture::Zeros(ScanGeometry::SingleLaserGrid(Eigen::Vector3d::Zero(), {8, 8}, 0.8),
                              TimeAxis::FromPath(400, bin, 0.0, false));
  for (int m = 0; m < nc.num_measurements(); ++m) {
    const auto pr = nc.geometry.pair(m);
    const double h = 0.5 * (nc.geometry.laser_points[pr.laser] - nc.geometry.sensor_points[pr.sensor]).norm();
    nc.histogram(m)[nc.time.BinOfPath(2 * std::sqrt(z * z + h * h))] = 1.0f;
  }
  auto pn = Prepare(nc, ReconOptions{});
  ASSERT_TRUE(pn.ok());
  auto mc = ToConfocalCube(*pn, false);
  ASSERT_TRUE(mc.ok()) << mc.status().ToString();
  EXPECT_TRUE(mc->used["midpoint_approximation"].get<bool>());
  for (int ix = 0; ix < mc->nx; ++ix) {
    const float* col = mc->column(ix, ix);
    int best = 0;
    for (int b = 0; b < mc->bins; ++b)
      if (col[b] > col[best]) best = b;
    EXPECT_NEAR((best + 0.5) * bin, 2 * z, 1.5 * bin) << ix;
  }
}

TEST(Lct, ResamplingOperatorMatchesThePaper) {
  const int m = 64;
  const SparseRows op = LctResamplingOperator(m);
  ASSERT_EQ(op.rows(), m);
  // Row i averages the t-samples with t^2 in v-bin i, weighted by 1/sqrt(x): each row's weights sum to the
  // mean of 1/sqrt(x) over its fine samples, and columns increase with rows (t = sqrt(v)).
  int last_col = 0;
  for (int i = 0; i < m; ++i) {
    double sum = 0, expect = 0;
    for (int k = op.row_start[i]; k < op.row_start[i + 1]; ++k) {
      sum += op.weight[k];
      EXPECT_GE(op.col[k], last_col - 1);
    }
    for (long x = static_cast<long>(i) * m + 1; x <= static_cast<long>(i + 1) * m; ++x)
      expect += 1.0 / std::sqrt(x) / m;
    EXPECT_NEAR(sum, expect, 1e-5);
    last_col = op.col[op.row_start[i]];
    // v-bin i holds t in [sqrt(i/m), sqrt((i+1)/m)): first column = floor(sqrt(i m)).
    EXPECT_EQ(op.col[op.row_start[i]],
              std::min(m - 1, static_cast<int>(std::ceil(std::sqrt(i * m + 1.0))) - 1));
  }
}

TEST(Fft, PlansAreReusedAcrossCallsOfEqualSize) {
  // A point at depth 0.3 m below grid point (4, 4) in a 8x8 confocal scan: path 2 sqrt(rho^2 + z^2).
  const double z = 0.3, bin = 0.006;
  Capture c =
      Capture::Zeros(ScanGeometry::ConfocalGrid({8, 8}, 0.4), TimeAxis::FromPath(128, bin, 0.0, false));
  const Eigen::Vector3d x(c.geometry.laser_points[4 * 8 + 4].x(), c.geometry.laser_points[4 * 8 + 4].y(), z);
  for (int m = 0; m < c.num_measurements(); ++m) {
    const int b = c.time.BinOfPath(2 * (x - c.geometry.laser_points[m]).norm());
    if (b >= 0) c.histogram(m)[b] = 1.0f;
  }
  auto lct = MakeMethod("lct");
  ASSERT_TRUE(lct.ok());
  ReconSummary s1, s2;
  auto v1 = (*lct)->Reconstruct(c, ReconOptions{}, &s1);
  ASSERT_TRUE(v1.ok()) << v1.status().ToString();
  const long plans = FftPlansCreated();
  auto v2 = (*lct)->Reconstruct(c, ReconOptions{}, &s2);
  ASSERT_TRUE(v2.ok());
  EXPECT_EQ(FftPlansCreated(), plans);
  EXPECT_TRUE(s2.parameters["plans_reused"].get<bool>());
  EXPECT_EQ(v1->values, v2->values);
  // The point is found where it is.
  size_t best = 0;
  for (size_t i = 0; i < v1->values.size(); ++i)
    if (v1->values[i] > v1->values[best]) best = i;
  const int iz = static_cast<int>(best % v1->nz), iy = static_cast<int>(best / v1->nz % v1->ny);
  const int ix = static_cast<int>(best / v1->nz / v1->ny);
  EXPECT_EQ(ix, 4);
  EXPECT_EQ(iy, 4);
  EXPECT_NEAR(v1->z[iz], z, 2 * bin);
}

TEST(Fft, PaddedTransformMatchesTheFullOne) {
  const int nx = 6, ny = 5, m = 8;
  const std::vector<int> dims = {2 * nx, 2 * ny, 2 * m};
  auto padded = PaddedFft3::Make(nx, ny, m, 2);
  auto full_r2c = FftPlan::Make(FftPlan::Kind::kR2C, dims, 1);
  auto full_c2r = FftPlan::Make(FftPlan::Kind::kC2R, dims, 1);
  ASSERT_TRUE(padded && full_r2c && full_c2r);
  const size_t nr = FftPlan::RealSize(dims), nc = FftPlan::ComplexSize(dims);
  ASSERT_EQ(padded->real_size(), nr);
  ASSERT_EQ(padded->complex_size(), nc);
  FftwBuffer<float> real(nr), out_full(nr), out_padded(nr);
  FftwBuffer<cfloat> spec_full(nc), spec_padded(nc);
  real.Zero();
  for (int ix = 0; ix < nx; ++ix)
    for (int iy = 0; iy < ny; ++iy)
      for (int iz = 0; iz < m; ++iz)
        real[(static_cast<size_t>(ix) * 2 * ny + iy) * 2 * m + iz] =
            std::sin(1.0f + ix + 3.0f * iy + 7.0f * iz);
  full_r2c->Execute(real.data(), spec_full.data());
  for (size_t i = 0; i < nc; ++i) spec_padded[i] = cfloat(99.0f, -1.0f);  // overwritten entirely
  padded->Forward(real.data(), spec_padded.data());
  for (size_t i = 0; i < nc; ++i) ASSERT_LT(std::abs(spec_full[i] - spec_padded[i]), 1e-4f) << i;
  full_c2r->Execute(spec_full.data(), out_full.data());
  padded->Inverse(spec_padded.data(), out_padded.data());
  for (int ix = 0; ix < nx; ++ix)
    for (int iy = 0; iy < ny; ++iy)
      for (int iz = 0; iz < m; ++iz) {
        const size_t i = (static_cast<size_t>(ix) * 2 * ny + iy) * 2 * m + iz;
        ASSERT_NEAR(out_padded[i], out_full[i], 1e-3f) << i;
        ASSERT_NEAR(out_padded[i], real[i] * nr, 1e-3f) << i;  // unnormalised round trip
      }
}

TEST(Backprojection, LaplacianFilterPeaksOnAStepEdgeBump) {
  Volume v = Volume::Zeros(Bounds{0, 1, 0, 1, 0, 1}, 1, 1, 32);
  for (int iz = 0; iz < 32; ++iz)
    v.at(0, 0, iz) = static_cast<float>(std::exp(-0.5 * (iz - 12) * (iz - 12) / 9.0));
  FilterLaplacianZ(&v, 1.0, 1);
  int best = 0;
  for (int iz = 0; iz < 32; ++iz) {
    EXPECT_GE(v.at(0, 0, iz), 0.0f);
    if (v.at(0, 0, iz) > v.at(0, 0, best)) best = iz;
  }
  EXPECT_EQ(best, 12);
  EXPECT_FLOAT_EQ(v.at(0, 0, 20), 0.0f);  // the blurred flanks (positive curvature) are removed
}

TEST(Surface, DepthMapThresholdSubvoxelAndMesh) {
  Volume v = Volume::Zeros(Bounds{-0.5, 0.5, -0.5, 0.5, 0.0, 1.0}, 4, 3, 20);
  // Column (1, 2): a peak between voxels 9 and 10; column (0, 0): weak; others empty.
  v.at(1, 2, 9) = 1.0f;
  v.at(1, 2, 10) = 1.0f;
  v.at(1, 2, 8) = 0.5f;
  v.at(1, 2, 11) = 0.5f;
  v.at(0, 0, 3) = 0.1f;
  v.at(2, 2, 5) = 0.8f;
  v.at(1, 1, 5) = 0.8f;
  v.at(2, 1, 5) = 0.8f;
  SurfaceOptions o;
  o.threshold = 0.2;
  const DepthMap d = ExtractDepthMap(v, o);
  EXPECT_EQ(d.depth.width, 4);
  EXPECT_EQ(d.depth.height, 3);
  EXPECT_NEAR(d.depth.at(ImageCol(1, 4), ImageRow(2, 3)), 0.5, 1e-6);  // between centres 0.475 and 0.525
  EXPECT_TRUE(std::isnan(d.depth.at(ImageCol(0, 4), ImageRow(0, 3))));
  EXPECT_TRUE(std::isnan(d.depth.at(ImageCol(3, 4), ImageRow(1, 3))));
  EXPECT_EQ(ImageRow(2, 3), 0);  // largest y at the top
  EXPECT_EQ(ImageCol(3, 4), 0);  // largest x at the left (seen from the wall)
  const Mesh mesh = MeshFromDepthMap(d);
  EXPECT_EQ(mesh.num_vertices(), 4);
  EXPECT_EQ(mesh.num_faces(), 2);  // the 2x2 block (1..2, 1..2)
  for (int f = 0; f < mesh.num_faces(); ++f) EXPECT_LT(mesh.face_normal(f).z(), 0.0);  // facing the wall
}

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
  const auto rgb = ErrorMapRgb(r, t, 0.05);
  EXPECT_EQ(rgb[3 * (3 * 10 + 3)], 220);      // missing: red
  EXPECT_EQ(rgb[3 * 0 + 2], 220);             // excess: blue
  EXPECT_EQ(rgb[3 * (9 * 10 + 0) + 1], 255);  // background: white
}

TEST(Phasor, FilterIsAComplexWaveletAtThePeak) {
  std::vector<float> h(256, 0.0f);
  h[100] = 1.0f;
  PhasorPulse pulse;
  pulse.wavelength_m = 0.04;
  pulse.sigma_m = 4 * 0.04 / 6;
  const auto p = PhasorFilter(h.data(), 256, 0.004, pulse);
  int best = 0;
  for (int i = 0; i < 256; ++i)
    if (std::abs(p[i]) > std::abs(p[best])) best = i;
  EXPECT_EQ(best, 100);
  // Phase advances by 2 pi per wavelength (10 bins of 4 mm) away from the peak.
  const double dphi = std::arg(p[105] / p[100]);
  EXPECT_NEAR(std::abs(dphi), kPi, 0.05);
  EXPECT_LT(std::abs(p[150]), 1e-3 * std::abs(p[100]));
}

TEST(Methods, FactoryListsTheMethodsAndRejectsOthers) {
  for (const std::string& n : MethodNames()) {
    auto m = MakeMethod(n);
    ASSERT_TRUE(m.ok()) << n;
    EXPECT_EQ((*m)->name(), n);
  }
  auto bad = MakeMethod("nope");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("bp, fbp, lct, fk, phasor"), std::string::npos);
  ReconOptions o;
  o.downsample = 0;
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace umbra::recon
