#include <gtest/gtest.h>

#include "core/mesh_io.h"
#include "sim/scenes.h"
#include "tests/support/test_support.h"

namespace umbra::sim {
namespace {

TEST(Scenes, EveryBuiltinIsAValidMeshInFrontOfTheWall) {
  SceneOptions o;
  o.depth_m = 0.8;
  o.size_m = 0.4;
  for (const std::string& name : BuiltinSceneNames()) {
    auto mesh = MakeScene("builtin:" + name, o);
    ASSERT_TRUE(mesh.ok()) << name << ": " << mesh.status().ToString();
    EXPECT_TRUE(mesh->Validate(false).ok()) << name;
    EXPECT_GT(mesh->num_faces(), 0) << name;
    Eigen::Vector3d lo, hi;
    mesh->bounding_box(&lo, &hi);
    EXPECT_GT(lo.z(), 0.0) << name;
    EXPECT_NEAR(0.5 * (lo.x() + hi.x()), 0.0, 0.05) << name;
    EXPECT_LE((hi - lo).maxCoeff(), 0.4 + 1e-9) << name;
    EXPECT_GE((hi - lo).maxCoeff(), 0.3) << name;
  }
}

TEST(Scenes, LettersAndPlateFaceTheWall) {
  for (const char* name : {"builtin:T", "builtin:S", "builtin:plate"}) {
    auto mesh = MakeScene(name, {});
    ASSERT_TRUE(mesh.ok());
    for (int f = 0; f < mesh->num_faces(); ++f) EXPECT_NEAR(mesh->face_normal(f).z(), -1.0, 1e-12) << name;
    Eigen::Vector3d lo, hi;
    mesh->bounding_box(&lo, &hi);
    EXPECT_NEAR(lo.z(), 0.5, 1e-12);
  }
}

TEST(Scenes, SphereFacesOutwardAndBowlInward) {
  SceneOptions o;
  auto sphere = MakeScene("builtin:sphere", o);
  auto bowl = MakeScene("builtin:bowl", o);
  ASSERT_TRUE(sphere.ok() && bowl.ok());
  const Eigen::Vector3d centre(0, 0, 0.5);
  auto centroid = [](const Mesh& m, int f) {
    return (m.vertices[m.faces[f][0]] + m.vertices[m.faces[f][1]] + m.vertices[m.faces[f][2]]) / 3.0;
  };
  for (int f = 0; f < sphere->num_faces(); ++f)
    EXPECT_GT(sphere->face_normal(f).dot(centroid(*sphere, f) - centre), 0.0);
  for (int f = 0; f < bowl->num_faces(); ++f) {
    EXPECT_LT(bowl->face_normal(f).dot(centroid(*bowl, f) - centre), 0.0);
    EXPECT_GE(centroid(*bowl, f).z(), 0.5);
  }
  EXPECT_NEAR(sphere->total_area(), 4 * 3.14159265 * 0.25 * 0.25, 0.03);
}

TEST(Scenes, PlacementTiltOffsetAlbedoAndRefinement) {
  SceneOptions o;
  o.tilt_deg = 90;
  o.offset = {0.1, 0.2, 0.3};
  o.albedo = 0.25;
  o.max_edge_m = 0.05;
  auto plate = MakeScene("builtin:plate", o);
  ASSERT_TRUE(plate.ok());
  EXPECT_NEAR(plate->face_normal(0).x(), -1.0, 1e-9);  // -z rotated by 90 degrees about y
  Eigen::Vector3d lo, hi;
  plate->bounding_box(&lo, &hi);
  EXPECT_NEAR(0.5 * (lo + hi).x(), 0.1, 1e-9);
  EXPECT_NEAR(0.5 * (lo + hi).z(), 0.8, 1e-9);
  EXPECT_EQ(plate->albedo, 0.25);
  EXPECT_NEAR(plate->total_area(), 0.25, 1e-9);
  for (const auto& f : plate->faces)
    for (int k = 0; k < 3; ++k)
      EXPECT_LE((plate->vertices[f[k]] - plate->vertices[f[(k + 1) % 3]]).norm(), 0.05 + 1e-12);
}

TEST(Scenes, ReadsMeshFilesAndReportsBadSpecs) {
  umbra::testing::TempDir dir;
  auto mesh = MakeScene("builtin:T", {});
  ASSERT_TRUE(mesh.ok());
  ASSERT_TRUE(WritePly(*mesh, dir.file("t.ply")).ok());
  SceneOptions o;
  o.offset = {0, 0, 0.1};
  auto read = MakeScene(dir.file("t.ply"), o);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->num_faces(), mesh->num_faces());
  EXPECT_NEAR(read->vertices[0].z(), mesh->vertices[0].z() + 0.1, 1e-6);
  auto missing = MakeScene(dir.file("none.ply"), {});
  EXPECT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("none.ply"), std::string::npos);
  auto unknown = MakeScene("builtin:teapot", {});
  EXPECT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("teapot"), std::string::npos);
  SceneOptions bad;
  bad.depth_m = -1;
  EXPECT_FALSE(MakeScene("builtin:T", bad).ok());
}

}  // namespace
}  // namespace umbra::sim
