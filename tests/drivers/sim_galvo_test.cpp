#include "drivers/sim/sim_galvo.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/units.h"

namespace umbra::drivers {
namespace {

TEST(SimGalvo, SettlesOnTheInjectedClockWithACriticallyDampedStep) {
  auto clock = std::make_shared<ManualClock>(100.0);
  auto bench = std::make_shared<SimOpticalBench>(clock);
  SimGalvo galvo({.settle_ms = 2.0, .limit_deg = 20.0}, bench);
  ASSERT_TRUE(galvo.MoveToAngles({10.0, -4.0}).ok());
  EXPECT_FALSE(bench->beam().on);  // blanked while moving
  // Halfway through the settling time the mirror is on its way, monotonically, and short of the target.
  const MirrorAngles quarter = galvo.PositionAt(100.0 + 0.5e-3);
  const MirrorAngles half = galvo.PositionAt(100.0 + 1.0e-3);
  EXPECT_GT(quarter.x_deg, 0.0);
  EXPECT_GT(half.x_deg, quarter.x_deg);
  EXPECT_LT(half.x_deg, 10.0);
  // At the settling time the residual is 1e-3 of the step.
  const double just_before = galvo.PositionAt(100.0 + 2.0e-3 - 1e-12).x_deg;
  EXPECT_NEAR(10.0 - just_before, 10.0 * 1e-3, 1e-6);

  ASSERT_TRUE(galvo.WaitSettled().ok());
  EXPECT_DOUBLE_EQ(clock->NowSeconds(), 100.0 + 2e-3);  // slept exactly the settling time
  auto pos = galvo.ReadPosition();
  ASSERT_TRUE(pos.ok());
  EXPECT_DOUBLE_EQ(pos->x_deg, 10.0);
  EXPECT_DOUBLE_EQ(pos->y_deg, -4.0);
  const BeamState beam = bench->beam();
  EXPECT_TRUE(beam.on);
  const Eigen::Vector3d expected = galvo.geometry().AnglesToWall({10.0, -4.0});
  EXPECT_TRUE(beam.laser_point.isApprox(expected));
  EXPECT_NEAR(beam.laser_point.z(), 0.0, 1e-12);
  EXPECT_TRUE(beam.sensor_point.isApprox(expected));  // confocal by default
}

// Non-confocal: a detection galvo steers the sensor point; the beam is on only when both mirrors settled.
TEST(SimGalvo, DetectionRoleSteersTheSensorPoint) {
  auto clock = std::make_shared<ManualClock>(0.0);
  auto bench = std::make_shared<SimOpticalBench>(clock);
  SimGalvo laser({.settle_ms = 1.0, .limit_deg = 20.0}, bench);
  SimGalvo detect({.settle_ms = 2.0, .limit_deg = 20.0, .role = SimGalvoRole::kDetect}, bench);
  const Eigen::Vector3d l(0.1, 0.0, 0.0), s(-0.2, 0.15, 0.0);
  ASSERT_TRUE(laser.MoveToAngles(laser.geometry().WallToAngles(l)).ok());
  ASSERT_TRUE(detect.MoveToAngles(detect.geometry().WallToAngles(s)).ok());
  ASSERT_TRUE(laser.WaitSettled().ok());
  EXPECT_FALSE(bench->beam().on);  // the SPAD's mirror still moves
  ASSERT_TRUE(detect.WaitSettled().ok());
  BeamState beam = bench->beam();
  EXPECT_TRUE(beam.on);
  EXPECT_TRUE(beam.laser_point.isApprox(l));
  EXPECT_TRUE(beam.sensor_point.isApprox(s));
  EXPECT_DOUBLE_EQ(clock->NowSeconds(), 2e-3);  // the moves overlapped
  // A new laser point keeps the SPAD where the detection galvo points.
  ASSERT_TRUE(laser.MoveToWallPoint(Eigen::Vector3d(0.0, -0.1, 0.0)).ok());
  beam = bench->beam();
  EXPECT_TRUE(beam.on);
  EXPECT_TRUE(beam.sensor_point.isApprox(s));
  EXPECT_NE(detect.Describe().find("detection"), std::string::npos);
}

TEST(SimGalvo, MovesToWallPointsAndPostsMarkers) {
  auto clock = std::make_shared<ManualClock>();
  auto bench = std::make_shared<SimOpticalBench>(clock);
  SimGalvo galvo({.settle_ms = 0.5, .limit_deg = 30.0}, bench);
  bench->SetFixedSensorPoint({0.1, 0.2, 0.0});
  ASSERT_TRUE(galvo.MoveToWallPoint({0.3, -0.2, 0.0}).ok());
  EXPECT_TRUE(bench->beam().laser_point.isApprox(Eigen::Vector3d(0.3, -0.2, 0.0)));
  EXPECT_TRUE(bench->beam().sensor_point.isApprox(Eigen::Vector3d(0.1, 0.2, 0.0)));
  ASSERT_TRUE(galvo.EmitMarker(1).ok());
  clock->Advance(1e-3);
  ASSERT_TRUE(galvo.EmitMarker(2).ok());
  const std::vector<MarkerEvent> markers = bench->TakeMarkers();
  ASSERT_EQ(markers.size(), 2u);
  EXPECT_EQ(markers[0].channel, 1);
  EXPECT_DOUBLE_EQ(markers[0].time_s, 0.5e-3);
  EXPECT_DOUBLE_EQ(markers[1].time_s, 1.5e-3);
  EXPECT_TRUE(bench->TakeMarkers().empty());
  EXPECT_EQ(galvo.EmitMarker(5).code(), StatusCode::kInvalidArgument);
}

TEST(SimGalvo, RejectsTargetsOutsideItsLimits) {
  auto bench = std::make_shared<SimOpticalBench>(std::make_shared<ManualClock>());
  SimGalvo galvo({.settle_ms = 1.0, .limit_deg = 5.0}, bench);
  Status s = galvo.MoveToAngles({5.5, 0.0});
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("sim galvo"), std::string::npos);
  EXPECT_TRUE(galvo.Park().ok());
}

TEST(GalvoGeometry, AnglesAndWallPointsRoundTrip) {
  GalvoGeometry g;
  g.mirror_position = {0.05, -0.1, -1.5};
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.4, 0.3, 0), Eigen::Vector3d(-0.7, 0.1, 0), Eigen::Vector3d(0.05, -0.1, 0)}) {
    const MirrorAngles a = g.WallToAngles(p);
    EXPECT_TRUE(g.AnglesToWall(a).isApprox(p, 1e-12)) << p.transpose();
  }
  const MirrorAngles straight = g.WallToAngles({0.05, -0.1, 0.0});
  EXPECT_DOUBLE_EQ(straight.x_deg, 0.0);
  EXPECT_DOUBLE_EQ(straight.y_deg, 0.0);
  EXPECT_NEAR(g.WallToAngles({1.55, -0.1, 0.0}).x_deg, 45.0, 1e-12);
  // Two mirrors 10 mm apart in a tilted frame: still the exact inverse, and the pincushion of a real pair
  // (x = (D / cos y + e) tan x, Marshall & Stutz) where the frame is the wall's.
  GalvoGeometry pair;
  pair.mirror_position = {0.05, -0.1, -1.5};
  pair.mirror_separation_m = 0.01;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.4, 0.3, 0), Eigen::Vector3d(-0.7, 0.1, 0)})
    EXPECT_TRUE(pair.AnglesToWall(pair.WallToAngles(p)).isApprox(p, 1e-12)) << p.transpose();
  const double x = 10.0 * kPi / 180, y = -4.0 * kPi / 180;
  const Eigen::Vector3d hit = pair.AnglesToWall({10.0, -4.0});
  EXPECT_NEAR(hit.x() - 0.05, (1.5 / std::cos(y) + 0.01) * std::tan(x), 1e-12);
  EXPECT_NEAR(hit.y() + 0.1, 1.5 * std::tan(y), 1e-12);
  pair.orientation = Eigen::AngleAxisd(0.05, Eigen::Vector3d(1, 2, 0).normalized()).toRotationMatrix();
  const Eigen::Vector3d q(0.4, 0.3, 0);
  EXPECT_TRUE(pair.AnglesToWall(pair.WallToAngles(q)).isApprox(q, 1e-12));
  EXPECT_TRUE(pair.Validate().ok());
  GalvoGeometry behind;
  behind.mirror_position = {0, 0, 0.5};
  EXPECT_FALSE(behind.Validate().ok());
}

}  // namespace
}  // namespace umbra::drivers
