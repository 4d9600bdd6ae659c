// The galvo fit on direct-return times made by the drivers' two-mirror ray model (GalvoGeometry, what the
// simulated galvo points the beam with) from a known mirror position, separation, wall tilt, gains, offsets
// and skew, plus Gaussian timing noise: the fitted mapping must land within 1 mm of the true wall points.
// (bench/calibration/calibration_eval gives the same figure on photon-level histograms.)
#include "calibration/galvo_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/units.h"
#include "drivers/galvo_scanner.h"
#include "tests/calibration/galvo_truth.h"

namespace umbra::calibration {
namespace {

struct Recording {
  std::vector<Eigen::Vector2d> volts;
  std::vector<double> times_ps;
  std::vector<Eigen::Vector3d> truth;
};

// A 32 x 32 scan over +-2 V; the truth through the simulated galvo's geometry.
Recording Simulate(double noise_ps, double time_zero_ps, unsigned seed) {
  const GalvoModel truth = testing::GalvoTruth();
  const drivers::GalvoGeometry g = truth.Geometry();
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_ps);
  Recording r;
  for (int i = 0; i < 32; ++i)
    for (int j = 0; j < 32; ++j) {
      const double vx = -2.0 + 4.0 * i / 31, vy = -2.0 + 4.0 * j / 31;
      const drivers::MirrorAngles a = truth.Angles(vx, vy);
      const drivers::GalvoRay<double> ray = drivers::TraceGalvoRay<double>(
          g.mirror_position, a.x_deg * kPi / 180, a.y_deg * kPi / 180, g.mirror_separation_m, g.orientation);
      r.volts.emplace_back(vx, vy);
      r.truth.push_back(g.AnglesToWall(a));
      const double round_trip = 2.0 * ray.path_m;
      r.times_ps.push_back(SecondsToPicoseconds(MetresToSeconds(round_trip)) + time_zero_ps + noise(rng));
    }
  return r;
}

GalvoFitOptions NominalStart() {
  GalvoFitOptions o;
  o.initial.mirror_position = Eigen::Vector3d(0.03, -0.02, -1.0);       // x, y known; distance guessed
  o.initial.mirror_separation_m = 0.012;                                // the data sheet's, held
  o.fit_separation = false, o.fit_tilt = false;                         // the tilt goes into offset x
  o.initial.gain_x_deg_per_v = -4.0, o.initial.gain_y_deg_per_v = 4.0;  // the data sheet's scale
  return o;
}

double RmsWallErrorMm(const Recording& r, const GalvoFitSummary& s) {
  double sum = 0;
  for (size_t m = 0; m < r.truth.size(); ++m) sum += (s.wall_points[m] - r.truth[m]).squaredNorm();
  return std::sqrt(sum / r.truth.size()) * 1e3;
}

TEST(GalvoFit, MappingWithinOneMillimetreFromTimesWithKnownTimeZero) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const Recording r = Simulate(/*noise_ps=*/5.0, /*time_zero_ps=*/1234.0, seed);
    GalvoFitOptions o = NominalStart();
    o.initial.time_zero_ps = 1234.0;  // from the timing calibration
    auto s = FitGalvo(r.volts, r.times_ps, o);
    ASSERT_TRUE(s.ok()) << s.status().message();
    const double rms_mm = RmsWallErrorMm(r, *s);
    RecordProperty("rms_wall_error_mm_seed_" + std::to_string(seed), std::to_string(rms_mm));
    EXPECT_LT(rms_mm, 1.0) << s->BriefReport();
    EXPECT_NEAR(s->model.mirror_position.z(), -1.25, 4 * s->uncertainty.mirror_position.z());
    EXPECT_NEAR(s->model.gain_x_deg_per_v, -3.9, 4 * s->uncertainty.gain_x_deg_per_v);
    EXPECT_NEAR(s->model.mirror_separation_m, 0.012, 4 * s->uncertainty.mirror_separation_m);
    EXPECT_NEAR(s->rms_residual_ps, 5.0, 0.5);
  }
}

// With the time zero free, the mirror distance, the gains and the time zero trade off almost exactly (the
// times fit to the noise with the wrong distance): the fit must say so through its uncertainty.
TEST(GalvoFit, FreeTimeZeroIsReportedAsPoorlyDetermined) {
  const Recording r = Simulate(/*noise_ps=*/2.0, /*time_zero_ps=*/-300.0, 7);
  GalvoFitOptions o = NominalStart();
  o.fit_time_zero = true;
  auto s = FitGalvo(r.volts, r.times_ps, o);
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_NEAR(s->rms_residual_ps, 2.0, 0.2);
  EXPECT_FALSE(s->uncertainty.mirror_position.z() < 0.005) << s->BriefReport();
  EXPECT_FALSE(s->uncertainty.time_zero_ps < 30.0) << s->BriefReport();
}

// The separation trades with the distance (only the X mirror's position is seen) and the tilt about the
// galvo's y axis with the X offset: freed, the fit must report both as undetermined.
TEST(GalvoFit, FreeSeparationAndTiltAreReportedAsPoorlyDetermined) {
  const Recording r = Simulate(/*noise_ps=*/5.0, /*time_zero_ps=*/0.0, 3);
  GalvoFitOptions o = NominalStart();
  o.fit_separation = true, o.fit_tilt = true;
  auto s = FitGalvo(r.volts, r.times_ps, o);
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_NEAR(s->rms_residual_ps, 5.0, 0.5);
  EXPECT_FALSE(s->uncertainty.mirror_separation_m < 0.1) << s->BriefReport();
  EXPECT_FALSE(s->uncertainty.tilt_deg < 1.0) << s->BriefReport();
}

// A held time zero off by dt moves the fit as a refit with it dt away does: its sigma adds exactly that
// sensitivity, in quadrature, to the distance's and the gains' sigmas.
TEST(GalvoFit, HeldTimeZeroSigmaIsPropagated) {
  const Recording r = Simulate(/*noise_ps=*/5.0, /*time_zero_ps=*/1234.0, 4);
  GalvoFitOptions o = NominalStart();
  o.initial.time_zero_ps = 1234.0;
  auto held = FitGalvo(r.volts, r.times_ps, o);
  o.initial.time_zero_ps = 1236.0;  // 2 ps off
  auto moved = FitGalvo(r.volts, r.times_ps, o);
  o.initial.time_zero_ps = 1234.0;
  o.time_zero_sigma_ps = 2.0;
  auto widened = FitGalvo(r.volts, r.times_ps, o);
  ASSERT_TRUE(held.ok() && moved.ok() && widened.ok());
  const auto added = [](double with, double without) { return std::sqrt(with * with - without * without); };
  const double dz = moved->model.mirror_position.z() - held->model.mirror_position.z();
  EXPECT_GT(std::abs(dz), 1e-4) << "2 ps of time zero is 0.3 mm of distance";
  EXPECT_NEAR(added(widened->uncertainty.mirror_position.z(), held->uncertainty.mirror_position.z()),
              std::abs(dz), 0.02 * std::abs(dz));
  EXPECT_NEAR(added(widened->uncertainty.gain_x_deg_per_v, held->uncertainty.gain_x_deg_per_v),
              std::abs(moved->model.gain_x_deg_per_v - held->model.gain_x_deg_per_v),
              0.05 * std::abs(moved->model.gain_x_deg_per_v - held->model.gain_x_deg_per_v) + 1e-7);
  EXPECT_EQ(widened->uncertainty.time_zero_ps, 2.0);
  EXPECT_EQ(widened->model.mirror_position.z(), held->model.mirror_position.z());
}

TEST(GalvoFit, TooFewPointsIsAnError) {
  Recording r = Simulate(1.0, 0.0, 1);
  r.volts.resize(8), r.times_ps.resize(8);
  EXPECT_FALSE(FitGalvo(r.volts, r.times_ps, NominalStart()).ok());
}

}  // namespace
}  // namespace umbra::calibration
