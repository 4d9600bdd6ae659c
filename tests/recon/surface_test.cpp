// recon/surface.h: depth maps from a volume (threshold, sub-voxel peak) and their meshes.
#include "recon/surface.h"

#include <gtest/gtest.h>

#include <cmath>

namespace umbra::recon {
namespace {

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
  o.noise_sigmas = 0;  // a handful of voxels: no noise statistics, no neighbourhoods
  o.min_neighbours = 0;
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

}  // namespace
}  // namespace umbra::recon
