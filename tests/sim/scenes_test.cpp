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
  for (const char* name : {"builtin:T", "builtin:S", "builtin:L", "builtin:plate"}) {
    auto mesh = MakeScene(name, {});
    ASSERT_TRUE(mesh.ok());
    for (int f = 0; f < mesh->num_faces(); ++f) EXPECT_NEAR(mesh->face_normal(f).z(), -1.0, 1e-12) << name;
    Eigen::Vector3d lo, hi;
    mesh->bounding_box(&lo, &hi);
    EXPECT_NEAR(lo.z(), 0.5, 1e-12);
  }
}

TEST(Scenes, LettersReadCorrectlySeenFromTheWall) {
  // Seen from the wall, +x is the reader's left (docs/formats.md): S's upper stroke and L's upright sit at
  // +x, S's lower stroke at -x. Size 0.5 m: strokes 0.1 m thick, S's verticals between y = +-0.05 and +-0.15.
  SceneOptions o;
  o.size_m = 0.5;
  auto s = MakeScene("builtin:S", o), l = MakeScene("builtin:L", o);
  ASSERT_TRUE(s.ok() && l.ok());
  auto centroid = [](const Mesh& m, int f) {
    return (m.vertices[m.faces[f][0]] + m.vertices[m.faces[f][1]] + m.vertices[m.faces[f][2]]) / 3.0;
  };
  int upper = 0, lower = 0;
  for (int f = 0; f < s->num_faces(); ++f) {
    const Eigen::Vector3d c = centroid(*s, f);
    if (c.y() > 0.06 && c.y() < 0.14) {
      EXPECT_GT(c.x(), 0.0) << "S's upper stroke on the reader's right";
      ++upper;
    }
    if (c.y() < -0.06 && c.y() > -0.14) {
      EXPECT_LT(c.x(), 0.0) << "S's lower stroke on the reader's left";
      ++lower;
    }
  }
  EXPECT_GT(upper, 0);
  EXPECT_GT(lower, 0);
  double foot_min_x = 1;
  for (int f = 0; f < l->num_faces(); ++f) {
    if (centroid(*l, f).y() > -0.15) {
      EXPECT_GT(centroid(*l, f).x(), 0.0) << "L's upright on the reader's right";
    } else {
      for (int k = 0; k < 3; ++k) foot_min_x = std::min(foot_min_x, l->vertices[l->faces[f][k]].x());
    }
  }
  EXPECT_NEAR(foot_min_x, -0.15, 1e-12);  // the foot reaches the reader's right (-x)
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
