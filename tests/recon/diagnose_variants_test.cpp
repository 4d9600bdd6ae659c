// The diagnosis' effect variants for real captures (issue 12): a response tail holding a fraction of the
// counts, a time offset per point, a similarity transform of the wall points, and gain drift over scan
// order beside the base model's albedo nuisance. Each recording is sampled photon by photon from a finer
// mesh than the diagnosis renders, with the effect hidden (the file carries the nominal sensor model and
// wall points); small captures (8 x 8 points, 128 bins), and each diagnosis tries the variant with the
// effects it could be mistaken for.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "recon/diagnose/diagnose.h"
#include "tests/recon/concealed_capture.h"

namespace umbra::recon::diagnose {
namespace {

using testing::ConcealedCase;

ConcealedCase Small(int seed) {
  ConcealedCase c;
  c.bins = 128;
  c.seed = seed;
  return c;
}

DiagnosisSummary DiagnoseWith(const ConcealedCase& c, std::vector<std::string> effects,
                              int albedo_degree = 2) {
  auto cc = testing::MakeConcealedCapture(c);
  EXPECT_TRUE(cc.ok()) << cc.status().message();
  if (!cc.ok()) return {};
  DiagnoseOptions o;
  o.effects = std::move(effects);
  o.albedo_degree = albedo_degree;
  auto s = Diagnose(cc->capture, cc->scene, o);
  EXPECT_TRUE(s.ok()) << s.status().message();
  return s.ok() ? *std::move(s) : DiagnosisSummary{};
}

// The ranked effects with their fitted values, for failure messages.
std::string Table(const DiagnosisSummary& s) {
  std::string v;
  for (const EffectFinding& f : s.effects) {
    v += "\n  " + f.name + "/" + f.variant + (f.accepted ? " accepted" : "") + " dBIC " +
         std::to_string(f.delta_bic);
    for (size_t j = 0; j < f.values.size() && j < 6; ++j) v += " " + std::to_string(f.values[j]);
  }
  for (const UntestedEffect& u : s.untested) v += "\n  untested " + u.name + ": " + u.reason;
  return v;
}

// The accepted effect (the only one): its form and fitted values.
const EffectFinding& Only(const DiagnosisSummary& s, const std::string& name, const std::string& variant) {
  static const EffectFinding none;
  std::printf("%s\n", Table(s).c_str());  // the fitted values, for docs/diagnosis.md
  EXPECT_EQ(s.verdict, std::vector<std::string>{name}) << Table(s);
  if (s.verdict.size() != 1) return none;
  EXPECT_EQ(s.effects[0].variant, variant) << Table(s);
  EXPECT_LT(s.final_deviance, s.base_deviance);
  return s.effects[0];
}

class Seeded : public ::testing::TestWithParam<int> {};

TEST_P(Seeded, NamesATailFractionOfTheResponse) {
  // 30 % of the response in a 150 ps exponential tail behind the nominal Gaussian (an EMG of a negligible
  // 0.1 ps tail; a fast part with a tail of its own is also a later mean: time_offset would name that).
  ConcealedCase c = Small(GetParam());
  c.point_truth = [](int, SensorModel* s) {
    s->irf.model = IrfModel::kEmg2;
    s->irf.tau_ps = 0.1;
    s->irf.tau2_ps = 150.0;
    s->irf.tail2_fraction = 0.3;
  };
  const DiagnosisSummary s =
      DiagnoseWith(c, {"temporal_blur", "afterpulsing", "background", "time_offset/global"});
  const EffectFinding& f = Only(s, "temporal_blur", "tail_fraction");
  ASSERT_EQ(f.values.size(), 2u);
  EXPECT_NEAR(f.values[0], 0.3, 0.2 * 0.3) << Table(s);
  EXPECT_NEAR(f.values[1], 150.0, 0.2 * 150.0) << Table(s);
}

TEST_P(Seeded, NamesATimeOffsetPerPoint) {
  // Independent delays of 25 ps rms, one per point.
  ConcealedCase c = Small(GetParam());
  std::mt19937 random(GetParam());
  std::normal_distribution<double> normal(0.0, 25.0);
  std::vector<double> truth(c.grid * c.grid);
  for (double& t : truth) t = normal(random);
  c.point_truth = [&](int m, SensorModel* s) { s->time_offset_ps[0] += truth[m]; };
  const DiagnosisSummary s = DiagnoseWith(c, {"time_offset", "temporal_blur/gaussian"});
  const EffectFinding& f = Only(s, "time_offset", "per_point");
  ASSERT_EQ(f.values.size(), truth.size());
  double error = 0.0, spread = 0.0;
  for (size_t m = 0; m < truth.size(); ++m) {
    error += (f.values[m] - truth[m]) * (f.values[m] - truth[m]);
    spread += truth[m] * truth[m];
  }
  EXPECT_LT(std::sqrt(error), 0.2 * std::sqrt(spread)) << Table(s);
}

TEST_P(Seeded, NamesAScaledAndRotatedGalvoMapping) {
  // The wall points 6 % further apart and rotated by 4 degrees about the grid's centre.
  ConcealedCase c = Small(GetParam());
  c.render_geometry = [](ScanGeometry* g) {
    const Eigen::Matrix2d map = 1.06 * Eigen::Rotation2Dd(4.0 * M_PI / 180.0).toRotationMatrix();
    for (auto* points : {&g->laser_points, &g->sensor_points})
      for (Eigen::Vector3d& q : *points) q.head<2>() = map * q.head<2>();
  };
  const DiagnosisSummary s = DiagnoseWith(c, {"geometry_error", "time_offset/global"});
  const EffectFinding& f = Only(s, "geometry_error", "similarity");
  ASSERT_EQ(f.values.size(), 4u);
  EXPECT_NEAR(f.values[2], 6.0, 0.2 * 6.0) << Table(s);
  EXPECT_NEAR(f.values[3], 4.0, 0.2 * 4.0) << Table(s);
  EXPECT_LT(std::hypot(f.values[0], f.values[1]), 10.0) << Table(s);  // mm
}

TEST_P(Seeded, AcceptsNoVariantOnACleanRecording) {
  const DiagnosisSummary s = DiagnoseWith(
      Small(GetParam()),
      {"temporal_blur/tail_fraction", "time_offset/per_point", "geometry_error/similarity", "gain_drift"});
  EXPECT_TRUE(s.verdict.empty()) << Table(s);
  EXPECT_TRUE(s.untested.empty()) << Table(s);
}

INSTANTIATE_TEST_SUITE_P(Seeds, Seeded, ::testing::Values(1, 2));

// An albedo varying smoothly over the wall (brighter to +x, darker to +y, bright again at both y edges).
void Albedo(int m, SensorModel* s) {
  const int grid = 8;
  const double u = (m / grid - 3.5) / 3.5, v = (m % grid - 3.5) / 3.5;
  s->gain[0] *= 1.0 + 0.3 * u - 0.25 * v + 0.15 * v * v;
}

TEST(AlbedoNuisance, AbsorbsAnAlbedoPatternThatScanOrderWouldOtherwiseName) {
  ConcealedCase c = Small(3);
  c.point_truth = Albedo;
  const DiagnosisSummary s = DiagnoseWith(c, {"gain_drift", "background"});
  EXPECT_TRUE(s.verdict.empty()) << Table(s);
  // Without the nuisance the same recording's albedo is named a gain drift over the serpentine scan.
  const DiagnosisSummary bare = DiagnoseWith(c, {"gain_drift", "background"}, /*albedo_degree=*/0);
  EXPECT_EQ(bare.verdict, std::vector<std::string>{"gain_drift"}) << Table(bare);
}

TEST(AlbedoNuisance, LeavesAGainDriftOverASerpentineScanToGainDrift) {
  // +40 % over the serpentine scan on top of the albedo pattern; 5e4 photons per point.
  ConcealedCase c = Small(4);
  c.photons_per_point = 5e4;
  c.point_truth = Albedo;
  c.gain_drift = 0.4;
  const DiagnosisSummary s = DiagnoseWith(c, {"gain_drift", "background"});
  const EffectFinding& f = Only(s, "gain_drift", "");
  ASSERT_EQ(f.values.size(), 1u);
  EXPECT_NEAR(f.values[0], 0.4, 0.2 * 0.4) << Table(s);
  // The same recording without an acquisition order: gain drift cannot be told from albedo.
  c.serpentine_order = false;
  const DiagnosisSummary unordered = DiagnoseWith(c, {"gain_drift", "background"});
  EXPECT_TRUE(unordered.verdict.empty()) << Table(unordered);
  ASSERT_EQ(unordered.untested.size(), 1u) << Table(unordered);
  EXPECT_EQ(unordered.untested[0].name, "gain_drift");
}

}  // namespace
}  // namespace umbra::recon::diagnose
