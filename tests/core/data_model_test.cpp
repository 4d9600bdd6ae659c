#include <gtest/gtest.h>

#include <cmath>

#include "core/atomic_file.h"
#include "core/capture.h"
#include "core/mesh.h"
#include "core/volume.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

TEST(TimeAxis, PathAndSecondsAgree) {
  const TimeAxis t = TimeAxis::FromPath(512, 0.0048, 0.3, false);
  EXPECT_NEAR(t.bin_width_s, 0.0048 / kSpeedOfLight, 1e-20);
  EXPECT_NEAR(t.path_start_m(), 0.3, 1e-12);
  EXPECT_EQ(t.BinOfPath(0.3), 0);
  EXPECT_EQ(t.BinOfPath(0.3 + 10.5 * 0.0048), 10);
  EXPECT_EQ(t.BinOfPath(0.29), -1);
  EXPECT_EQ(t.BinOfPath(0.3 + 512 * 0.0048), -1);
  EXPECT_TRUE(t.Validate().ok());
  EXPECT_FALSE(TimeAxis{}.Validate().ok());
}

TEST(ScanGeometry, ConfocalGridUsesCellCentresXMajor) {
  const ScanGeometry g = ScanGeometry::ConfocalGrid({4, 2}, 1.0);
  ASSERT_EQ(g.num_measurements(), 8);
  // x first: index = ix * ny + iy
  EXPECT_DOUBLE_EQ(g.sensor_points[0].x(), -0.375);
  EXPECT_DOUBLE_EQ(g.sensor_points[0].y(), -0.25);
  EXPECT_DOUBLE_EQ(g.sensor_points[1].x(), -0.375);
  EXPECT_DOUBLE_EQ(g.sensor_points[1].y(), 0.25);
  EXPECT_DOUBLE_EQ(g.sensor_points[7].x(), 0.375);
  EXPECT_EQ(g.pair(5).laser, 5);
  EXPECT_EQ(g.pair(5).sensor, 5);
  EXPECT_TRUE(g.Validate().ok());
}

TEST(ScanGeometry, NonConfocalPairsEnumerateLaserMajor) {
  const ScanGeometry g = ScanGeometry::LaserSensorGrids({2, 2}, 0.5, {3, 3}, 1.0);
  ASSERT_EQ(g.num_measurements(), 36);
  EXPECT_EQ(g.pair(10).laser, 1);
  EXPECT_EQ(g.pair(10).sensor, 1);
  EXPECT_TRUE(g.Validate().ok());
}

TEST(ScanGeometry, WallLegsJoinEachOriginToItsOwnWallPoint) {
  // Laser grid 2x2 over 0.5 m (points at +-0.125), sensor grid 3x3 over 1 m (points at -1/3, 0, 1/3).
  ScanGeometry g = ScanGeometry::LaserSensorGrids({2, 2}, 0.5, {3, 3}, 1.0);
  g.laser_origin = Eigen::Vector3d(0.125, 0.125, -1.0);
  g.sensor_origin = Eigen::Vector3d(0.0, 0.0, -2.0);
  // Measurement 10: laser 1 at (-0.125, 0.125, 0), sensor 1 at (-1/3, 0, 0).
  const double laser_leg = std::hypot(0.25, 1.0);
  const double sensor_leg = std::hypot(1.0 / 3.0, 2.0);
  EXPECT_NEAR(g.WallLegsLength(10), laser_leg + sensor_leg, 1e-12);
  // Measurement 4: sensor 4 is the grid centre, straight above the sensor origin.
  EXPECT_NEAR(g.WallLegsLength(4), std::hypot(0.25, 0.25, 1.0) + 2.0, 1e-12);
}

TEST(ScanGeometry, ValidateCatchesBadNormals) {
  ScanGeometry g = ScanGeometry::ConfocalGrid({2, 2}, 1.0);
  g.sensor_normals[3] = Eigen::Vector3d(0, 0, 2);
  EXPECT_FALSE(g.Validate().ok());
}

TEST(Capture, ZerosHasConsistentSizes) {
  Capture c = Capture::Zeros(ScanGeometry::ConfocalGrid({3, 3}, 1.0), TimeAxis::FromPath(16, 0.01, 0, false));
  EXPECT_TRUE(c.Validate().ok());
  EXPECT_EQ(c.histogram(8).size(), 16u);
  c.raw_counts.assign(5, 1);
  EXPECT_FALSE(c.Validate().ok());
}

TEST(Mesh, AreaNormalAndAppend) {
  Mesh m;
  m.vertices = {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
  m.faces = {{0, 1, 2}};
  EXPECT_DOUBLE_EQ(m.face_area(0), 0.5);
  EXPECT_TRUE(m.face_normal(0).isApprox(Eigen::Vector3d(0, 0, 1)));
  Mesh other = m;
  other.albedo = 0.5;
  m.Append(other);
  EXPECT_EQ(m.num_faces(), 2);
  EXPECT_DOUBLE_EQ(m.face_albedo_at(1), 0.5);
  EXPECT_DOUBLE_EQ(m.face_albedo_at(0), 1.0);
  m.faces.push_back({0, 1, 9});
  m.face_albedo.push_back(1.0);
  EXPECT_FALSE(m.Validate().ok());
}

TEST(Volume, IndexingIsXMajorZFastest) {
  Volume v = Volume::Zeros({-1, 1, -1, 1, 0, 2}, 2, 3, 4);
  EXPECT_EQ(v.index(1, 2, 3), 23u);
  EXPECT_DOUBLE_EQ(v.z[0], 0.25);
  EXPECT_TRUE(v.Validate().ok());
}

TEST(AtomicFile, FailedWriteLeavesNothing) {
  testing::TempDir dir;
  const std::string path = dir.file("out.bin");
  Status s = WriteFileAtomically(path, [](const std::string& tmp) {
    testing::WriteTextFile(tmp, "partial");
    return IoError("simulated failure");
  });
  EXPECT_FALSE(s.ok());
  EXPECT_TRUE(testing::ListDir(dir.path()).empty());
  ASSERT_TRUE(WriteBytesAtomically(path, "hello").ok());
  EXPECT_EQ(testing::ReadTextFile(path), "hello");
  EXPECT_EQ(testing::ListDir(dir.path()).size(), 1u);
}

TEST(AtomicFile, MissingFolderIsNamed) {
  Status s = WriteBytesAtomically("/nonexistent-umbra/x.h5", "x");
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("/nonexistent-umbra"), std::string::npos);
}

}  // namespace
}  // namespace umbra
