// Marching cubes: the case table, an analytic sphere (closed, on the sphere, area, Euler characteristic,
// outward winding), a plane (flat at the right z, facing the wall) and an empty volume.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <map>
#include <numbers>

#include "core/mesh_io.h"
#include "recon/marching_cubes.h"
#include "recon/outputs.h"
#include "tests/support/test_support.h"

namespace umbra::recon {
namespace {

TEST(MarchingCubes, TableUsesExactlyTheCrossedEdges) {
  const auto& table = MarchingCubesTable();
  EXPECT_TRUE(table[0].empty());
  EXPECT_TRUE(table[255].empty());
  EXPECT_EQ(table[1].size(), 1u);
  EXPECT_EQ(table[3].size(), 2u);  // two corners along x: a quadrilateral
  for (int mask = 0; mask < 256; ++mask) {
    int crossed = 0, used = 0;
    for (int e = 0; e < 12; ++e) {
      const int axis = e / 4;
      int k = 0, a = -1;
      for (int c = 0; c < 8 && a < 0; ++c)
        if (!(c & (1 << axis)) && k++ == e % 4) a = c;
      const int b = a | (1 << axis);
      if (((mask >> a) & 1) != ((mask >> b) & 1)) crossed |= 1 << e;
    }
    for (const auto& t : table[mask])
      for (int e : t) used |= 1 << e;
    EXPECT_EQ(used, crossed) << "case " << mask;
  }
}

struct Topology {
  long vertices = 0, edges = 0, faces = 0;
  bool closed = true, oriented = true;
};

Topology Analyse(const Mesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& f : mesh.faces)
    for (int k = 0; k < 3; ++k) ++directed[{f[k], f[(k + 1) % 3]}];
  Topology t;
  t.vertices = mesh.num_vertices();
  t.faces = mesh.num_faces();
  for (const auto& [e, n] : directed) {
    if (n != 1) t.oriented = false;
    const auto back = directed.find({e.second, e.first});
    if (back == directed.end()) t.closed = false;
    if (e.first < e.second || back == directed.end()) ++t.edges;
  }
  return t;
}

// f = 2R - |x - c| (positive inside 2R), c at a voxel centre: peak 2R, so level 0.5 is the sphere of radius
// R.
Volume SphereField(double radius, int n) {
  Volume v = Volume::Zeros(Bounds{-1, 1, -1, 1, -1, 1}, n, n, n);
  for (int ix = 0; ix < n; ++ix)
    for (int iy = 0; iy < n; ++iy)
      for (int iz = 0; iz < n; ++iz) {
        const double r = std::sqrt(v.x[ix] * v.x[ix] + v.y[iy] * v.y[iy] + v.z[iz] * v.z[iz]);
        v.at(ix, iy, iz) = static_cast<float>(std::max(0.0, 2 * radius - r));
      }
  return v;
}

TEST(MarchingCubes, SphereIsClosedOnTheSphereWithTheRightAreaAndOutwardNormals) {
  const double radius = 0.6;
  const Volume v = SphereField(radius, 33);  // voxel 2/33 m, centre voxel 16 at the origin
  ASSERT_FLOAT_EQ(v.max_value(), static_cast<float>(2 * radius));
  const Mesh mesh = ExtractIsosurface(v, IsosurfaceOptions{0.5});
  ASSERT_GT(mesh.num_faces(), 1000);
  EXPECT_TRUE(mesh.Validate(/*allow_degenerate=*/false).ok());
  const double half_voxel = 0.5 * v.voxel_size_x();
  for (const auto& p : mesh.vertices) EXPECT_NEAR(p.norm(), radius, half_voxel);
  const double sphere_area = 4 * std::numbers::pi * radius * radius;
  EXPECT_NEAR(mesh.total_area(), sphere_area, 0.03 * sphere_area);
  const Topology t = Analyse(mesh);
  EXPECT_TRUE(t.closed);
  EXPECT_TRUE(t.oriented);
  EXPECT_EQ(t.vertices - t.edges + t.faces, 2);
  // Outward normals: positive enclosed volume (divergence theorem), and the side facing the wall points -z.
  double volume = 0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const auto& a = mesh.vertices[mesh.faces[f][0]];
    const auto& b = mesh.vertices[mesh.faces[f][1]];
    const auto& c = mesh.vertices[mesh.faces[f][2]];
    volume += a.dot(b.cross(c)) / 6;
    const Eigen::Vector3d centroid = (a + b + c) / 3;
    if (centroid.z() < -0.8 * radius) {
      EXPECT_LT(mesh.face_normal(f).z(), 0) << f;
    }
    EXPECT_GT(mesh.face_normal(f).dot(centroid.normalized()), 0.5) << f;
  }
  const double sphere_volume = 4.0 / 3 * std::numbers::pi * radius * radius * radius;
  EXPECT_NEAR(volume, sphere_volume, 0.05 * sphere_volume);
}

TEST(MarchingCubes, PlaneIsFlatAtTheRightDepthAndFacesTheWall) {
  // Filled behind z0 (a target facing the wall): a linear ramp from 0 to 1 over 0.1 m centred on z0.
  const double z0 = 0.43;
  Volume v = Volume::Zeros(Bounds{-0.5, 0.5, -0.5, 0.5, 0.0, 1.0}, 16, 16, 40);
  for (int ix = 0; ix < v.nx; ++ix)
    for (int iy = 0; iy < v.ny; ++iy)
      for (int iz = 0; iz < v.nz; ++iz)
        v.at(ix, iy, iz) = static_cast<float>(std::clamp((v.z[iz] - z0) / 0.1 + 0.5, 0.0, 1.0));
  const Mesh mesh = ExtractIsosurface(v, IsosurfaceOptions{0.5});
  ASSERT_GT(mesh.num_faces(), 0);
  EXPECT_EQ(mesh.num_vertices(), 16 * 16);  // one per z-edge crossing, shared
  for (const auto& p : mesh.vertices) EXPECT_NEAR(p.z(), z0, 1e-5);
  for (int f = 0; f < mesh.num_faces(); ++f) EXPECT_NEAR(mesh.face_normal(f).z(), -1.0, 1e-6);
  const double side = v.x.back() - v.x.front();
  EXPECT_NEAR(mesh.total_area(), side * side, 1e-6);
}

TEST(MarchingCubes, EmptyVolumeGivesAnEmptyMeshThatWritesAndReadsBack) {
  const Volume v = Volume::Zeros(Bounds{-0.5, 0.5, -0.5, 0.5, 0.0, 1.0}, 8, 8, 8);
  const Mesh mesh = ExtractIsosurface(v, IsosurfaceOptions{});
  EXPECT_EQ(mesh.num_vertices(), 0);
  EXPECT_EQ(mesh.num_faces(), 0);
  EXPECT_EQ(MarchingCubes(v, 1.0f).num_faces(), 0);  // nothing above an absolute isovalue either
  testing::TempDir tmp;
  ASSERT_TRUE(WritePly(mesh, tmp.file("empty.ply")).ok());
  auto back = ReadMesh(tmp.file("empty.ply"));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->num_vertices(), 0);
  EXPECT_EQ(back->num_faces(), 0);
}

TEST(MarchingCubes, ReconstructionFolderCanHoldTheIsosurface) {
  Volume v = Volume::Zeros(Bounds{-0.4, 0.4, -0.4, 0.4, 0.0, 1.0}, 16, 16, 50);
  for (int ix = 4; ix < 12; ++ix)
    for (int iy = 4; iy < 12; ++iy)
      for (int iz = 24; iz < 27; ++iz) v.at(ix, iy, iz) = 1.0f;
  testing::TempDir tmp;
  SurfaceOptions surface;
  surface.mesh = SurfaceMesh::kIsosurface;
  nlohmann::json report = {{"method", "test"}};
  ASSERT_TRUE(WriteReconstruction(tmp.file("r"), v, surface, &report).ok());
  auto mesh = ReadMesh(tmp.file("r") + "/surface.ply");
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  const Topology t = Analyse(*mesh);
  EXPECT_TRUE(t.closed);
  EXPECT_EQ(t.vertices - t.edges + t.faces, 2);  // a box: genus 0
  EXPECT_EQ(report["surface"]["mesh"], "isosurface");
  EXPECT_EQ(report["surface"]["mesh_faces"], mesh->num_faces());
  // Empty volume: an empty surface.ply, still written.
  const Volume empty = Volume::Zeros(Bounds{-0.4, 0.4, -0.4, 0.4, 0.0, 1.0}, 8, 8, 8);
  ASSERT_TRUE(WriteReconstruction(tmp.file("e"), empty, surface, &report).ok());
  auto none = ReadMesh(tmp.file("e") + "/surface.ply");
  ASSERT_TRUE(none.ok()) << none.status().ToString();
  EXPECT_EQ(none->num_faces(), 0);
  surface.iso_level = 1.0;
  EXPECT_FALSE(surface.Validate().ok());
}

}  // namespace
}  // namespace umbra::recon
