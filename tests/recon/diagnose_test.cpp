// The mismatch diagnosis on recordings with one concealed effect each (sampled photon by photon from a
// finer mesh than the diagnosis renders; the file carries the nominal sensor model), on clean controls and
// on two effects at once: it must name the effect, recover its parameter within 20 % and accept nothing on
// the controls.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "recon/diagnose/diagnose.h"
#include "tests/recon/concealed_capture.h"

namespace umbra::recon::diagnose {
namespace {

using testing::ConcealedCase;

DiagnosisSummary DiagnoseCase(const ConcealedCase& c, const DiagnoseOptions& options = {}) {
  auto cc = testing::MakeConcealedCapture(c);
  EXPECT_TRUE(cc.ok()) << cc.status().message();
  if (!cc.ok()) return {};
  auto s = Diagnose(cc->capture, cc->scene, options);
  EXPECT_TRUE(s.ok()) << s.status().message();
  return s.ok() ? *std::move(s) : DiagnosisSummary{};
}

std::string Verdict(const DiagnosisSummary& s) {
  std::string v;
  for (const std::string& n : s.verdict) v += n + " ";
  for (const EffectFinding& f : s.effects) {
    v += "\n  " + f.name + (f.variant.empty() ? "" : "/" + f.variant) + " dBIC " +
         std::to_string(f.delta_bic) + " params";
    for (double p : f.values) v += " " + std::to_string(p);
  }
  return v;
}

// The fitted value of `effect`'s parameter `index` after the joint refit.
double Fitted(const DiagnosisSummary& s, const std::string& effect, int index) {
  for (const EffectFinding& f : s.effects)
    if (f.name == effect) return f.values[index];
  return NAN;
}

class Control : public ::testing::TestWithParam<int> {};
TEST_P(Control, AcceptsNothingOnACleanRecording) {
  ConcealedCase c;
  c.seed = GetParam();
  const DiagnosisSummary s = DiagnoseCase(c);
  EXPECT_TRUE(s.verdict.empty()) << Verdict(s);
  EXPECT_LT(s.base_deviance / (s.measurements * s.bins), 1.2);
  // The flexible forms are tried only when named (effect.h: tried_by_default).
  for (const EffectFinding& f : s.effects) {
    EXPECT_NE(f.variant, "per_point") << Verdict(s);
    EXPECT_NE(f.variant, "similarity") << Verdict(s);
  }
}
INSTANTIATE_TEST_SUITE_P(Seeds, Control, ::testing::Values(1, 2));

struct OneEffect {
  std::string name;
  ConcealedCase data;
  int parameter = 0;  // which parameter of the effect is checked
  double truth = 0.0;
  std::string variant = "";  // the form the accepted effect must have (effect.h)
};

void PrintTo(const OneEffect& e, std::ostream* os) { *os << e.name << e.variant; }

class Concealed : public ::testing::TestWithParam<std::tuple<OneEffect, int>> {};
TEST_P(Concealed, NamesTheEffectAndRecoversItsParameter) {
  auto [e, seed] = GetParam();
  e.data.seed = seed;
  const DiagnosisSummary s = DiagnoseCase(e.data);
  ASSERT_EQ(s.verdict.size(), 1u) << Verdict(s);
  EXPECT_EQ(s.verdict[0], e.name) << Verdict(s);
  EXPECT_EQ(s.effects[0].variant, e.variant) << Verdict(s);
  EXPECT_NEAR(Fitted(s, e.name, e.parameter), e.truth, 0.2 * std::abs(e.truth)) << Verdict(s);
  EXPECT_LT(s.final_deviance, s.base_deviance);
}

OneEffect Blur() {
  OneEffect e{"temporal_blur", {}, 0, 30.0, "gaussian"};
  e.data.extra_sigma_ps = 30.0;
  return e;
}
// The slow diffusion tail of a SPAD: a 60 ps exponential tail on the Gaussian IRF.
OneEffect TailBlur() {
  OneEffect e{"temporal_blur", {}, 0, 60.0, "exponential_tail"};
  e.data.extra_tail_ps = 60.0;
  return e;
}
// A box of four bins (64 ps).
OneEffect BoxBlur() {
  OneEffect e{"temporal_blur", {}, 0, 64.0, "box"};
  e.data.box_ps = 64.0;
  return e;
}
OneEffect Offset() {
  OneEffect e{"time_offset", {}, 0, 40.0, "global"};
  e.data.time_offset_ps = 40.0;
  return e;
}
OneEffect SerpentineLag() {
  OneEffect e{"time_offset", {}, 1, 30.0, "global"};
  e.data.row_alternation_ps = 30.0;
  return e;
}
OneEffect MoreBackground() {
  OneEffect e{"background", {}, 0, 1.0};
  e.data.extra_background = 1.0;
  return e;
}
OneEffect Afterpulses() {
  OneEffect e{"afterpulsing", {}, 0, 0.05};
  e.data.afterpulsing_probability = 0.05;
  e.data.afterpulsing_tau_ns = 1.0;
  return e;
}
OneEffect DeadTime() {
  OneEffect e{"pile_up", {}, 0, 2.0};
  e.data.dead_time_ns = 2.0;
  e.data.photons_per_point = 5e4;
  return e;
}
OneEffect Drift() {
  OneEffect e{"gain_drift", {}, 0, 0.3};
  e.data.gain_drift = 0.3;
  return e;
}
INSTANTIATE_TEST_SUITE_P(Effects, Concealed,
                         ::testing::Combine(::testing::Values(Blur(), TailBlur(), BoxBlur(), Offset(),
                                                              SerpentineLag(), MoreBackground(),
                                                              Afterpulses(), DeadTime(), Drift()),
                                            ::testing::Values(1, 2)),
                         [](const auto& info) {
                           const OneEffect& e = std::get<0>(info.param);
                           return e.name + (e.variant.empty() ? "" : "_" + e.variant) +
                                  (e.parameter ? "_parameter" + std::to_string(e.parameter) : "") + "_seed" +
                                  std::to_string(std::get<1>(info.param));
                         });

TEST(ConcealedTwoEffects, NamesBothAndRecoversBoth) {
  ConcealedCase c;
  c.extra_sigma_ps = 30.0;
  c.extra_background = 1.0;
  c.seed = 3;
  const DiagnosisSummary s = DiagnoseCase(c);
  ASSERT_EQ(s.verdict.size(), 2u) << Verdict(s);
  EXPECT_NEAR(Fitted(s, "temporal_blur", 0), 30.0, 6.0) << Verdict(s);
  EXPECT_NEAR(Fitted(s, "background", 0), 1.0, 0.2) << Verdict(s);
}

// A delay of its own per scan row (up to 40 ps): named time_offset per_row, every row's delay recovered to
// within 20 % of the largest.
class ConcealedRowOffsets : public ::testing::TestWithParam<int> {};
TEST_P(ConcealedRowOffsets, RecoversEveryRowsDelay) {
  ConcealedCase c;
  c.seed = GetParam();
  c.row_offsets_ps = {40.0, -20.0, 0.0, 30.0, -40.0, 10.0, 25.0, -30.0};
  const DiagnosisSummary s = DiagnoseCase(c);
  ASSERT_EQ(s.verdict.size(), 1u) << Verdict(s);
  EXPECT_EQ(s.verdict[0], "time_offset") << Verdict(s);
  ASSERT_EQ(s.effects[0].variant, "per_row") << Verdict(s);
  for (int r = 0; r < 8; ++r)
    EXPECT_NEAR(s.effects[0].values[r], c.row_offsets_ps[r], 8.0) << "row " << r << Verdict(s);
}
INSTANTIATE_TEST_SUITE_P(Seeds, ConcealedRowOffsets, ::testing::Values(1, 2));

// Transport effects (re-rendered): one recording per seed, both parameters checked.
class ConcealedTransport : public ::testing::TestWithParam<int> {};

// The scan grid rendered 40 mm right and 30 mm down of where the file says it is.
TEST_P(ConcealedTransport, RecoversAShiftOfTheWallPoints) {
  ConcealedCase c;
  c.seed = GetParam();
  c.wall_shift_x_m = 0.04;
  c.wall_shift_y_m = -0.03;
  const DiagnosisSummary s = DiagnoseCase(c);
  ASSERT_EQ(s.verdict.size(), 1u) << Verdict(s);
  EXPECT_EQ(s.verdict[0], "geometry_error") << Verdict(s);
  EXPECT_NEAR(Fitted(s, "geometry_error", 0), 40.0, 8.0) << Verdict(s);
  EXPECT_NEAR(Fitted(s, "geometry_error", 1), -30.0, 6.0) << Verdict(s);
  EXPECT_LT(s.final_deviance, s.base_deviance);
}

// A glossy plate (Blinn-Phong weight 0.4, exponent 30) the diagnosis is given as Lambertian.
TEST_P(ConcealedTransport, RecoversAGlossyLobe) {
  ConcealedCase c;
  c.seed = GetParam();
  c.specular = 0.4;
  c.shininess = 30.0;
  const DiagnosisSummary s = DiagnoseCase(c);
  ASSERT_EQ(s.verdict.size(), 1u) << Verdict(s);
  EXPECT_EQ(s.verdict[0], "non_lambertian") << Verdict(s);
  EXPECT_NEAR(Fitted(s, "non_lambertian", 0), 0.4, 0.08) << Verdict(s);
  EXPECT_NEAR(Fitted(s, "non_lambertian", 1), 30.0, 6.0) << Verdict(s);
  EXPECT_LT(s.final_deviance, s.base_deviance);
}
INSTANTIATE_TEST_SUITE_P(Seeds, ConcealedTransport, ::testing::Values(1, 2));

// Interreflections: recordings path-traced to six bounces; the diagnosis renders three (with self-occlusion:
// the bowl's rim hides part of its inside from the outer wall points) and is given the path tracer's later
// bounces as the interreflection effect.
ConcealedCase PathTraced(const std::string& scene, int bounces, int seed) {
  ConcealedCase c;
  c.scene = scene;
  c.tilt_deg = 0.0;
  c.sphere_subdivisions = 1;
  c.path_traced_bounces = bounces;
  c.seed = seed;
  return c;
}

DiagnosisSummary DiagnoseWithVisibility(const ConcealedCase& c) {
  DiagnoseOptions o;
  o.accuracy.visibility = true;
  return DiagnoseCase(c, o);
}

class ConcealedInterreflection : public ::testing::TestWithParam<int> {};

// The inside of a bowl facing the wall: its 4th+ bounces are about a tenth of the light (albedo 1, so
// the weight is 1).
TEST_P(ConcealedInterreflection, NamesInterreflectionsInABowl) {
  const DiagnosisSummary s = DiagnoseWithVisibility(PathTraced("builtin:bowl", 6, GetParam()));
  ASSERT_EQ(s.verdict.size(), 1u) << Verdict(s);
  EXPECT_EQ(s.verdict[0], "interreflection") << Verdict(s);
  EXPECT_NEAR(Fitted(s, "interreflection", 0), 1.0, 0.2) << Verdict(s);
  EXPECT_LT(s.final_deviance, s.base_deviance);
}

// Controls: a convex scene path-traced to six bounces (nothing bounces twice) and the bowl path-traced
// to three (the effect could add light, the recording has none).
TEST_P(ConcealedInterreflection, AcceptsNothingOnAConvexScene) {
  const DiagnosisSummary convex = DiagnoseWithVisibility(PathTraced("builtin:sphere", 6, GetParam()));
  EXPECT_TRUE(convex.verdict.empty()) << Verdict(convex);
}
TEST_P(ConcealedInterreflection, AcceptsNothingOnThreeBounces) {
  const DiagnosisSummary three = DiagnoseWithVisibility(PathTraced("builtin:bowl", 3, GetParam()));
  EXPECT_TRUE(three.verdict.empty()) << Verdict(three);
  EXPECT_LT(three.base_deviance / (three.measurements * three.bins), 1.2);
}
INSTANTIATE_TEST_SUITE_P(Seeds, ConcealedInterreflection, ::testing::Values(1, 2));
}  // namespace
}  // namespace umbra::recon::diagnose
