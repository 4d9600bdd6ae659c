// The reconstruction folder: every file of DESIGN.md section 3, read back; nothing left behind on failure.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/json_io.h"
#include "core/mesh_io.h"
#include "recon/outputs.h"
#include "tests/support/test_support.h"

namespace umbra::recon {
namespace {

Volume PlateVolume() {
  Volume v = Volume::Zeros(Bounds{-0.4, 0.4, -0.4, 0.4, 0.0, 1.0}, 16, 16, 50);
  for (int ix = 4; ix < 12; ++ix)
    for (int iy = 4; iy < 12; ++iy) v.at(ix, iy, 25) = 1.0f;
  return v;
}

TEST(Outputs, WritesEveryFileAndReadsBack) {
  testing::TempDir tmp;
  const std::string dir = tmp.file("recon");
  nlohmann::json report = {{"method", "test"}, {"parameters", {}}, {"timings_s", {{"total", 0.1}}}};
  ASSERT_TRUE(WriteReconstruction(dir, PlateVolume(), SurfaceOptions{}, &report).ok());
  for (const char* f : {"volume.h5", "surface.ply", "depth.exr", "depth.png", "mip.png", "report.json"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  EXPECT_EQ(testing::ListDir(tmp.path()).size(), 1u);  // no staging folder left
  auto files = ReadReconstruction(dir);
  ASSERT_TRUE(files.ok()) << files.status().ToString();
  EXPECT_EQ(files->volume.nz, 50);
  int valid = 0;
  for (float z : files->depth.pixels) {
    if (std::isnan(z)) continue;
    ++valid;
    EXPECT_NEAR(z, files->volume.z[25], 1e-6);
  }
  EXPECT_EQ(valid, 64);
  auto mesh = ReadMesh(dir + "/surface.ply");
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  EXPECT_EQ(mesh->num_faces(), 2 * 7 * 7);
  auto j = ReadJsonFile(dir + "/report.json");
  ASSERT_TRUE(j.ok());
  EXPECT_EQ((*j)["method"], "test");
  EXPECT_EQ((*j)["surface"]["surface_pixels"], 64);
}

TEST(Outputs, DepthColourRangeIgnoresStrayColumns) {
  // A plate at 0.5 m with 1 cm of spread in a 0..1 m volume, and three stray columns at 0.05 and 0.95 m.
  Image depth = Image::Zeros(16, 16);
  for (int i = 0; i < 256; ++i) depth.pixels[i] = i % 4 == 0 ? NAN : 0.495f + 0.01f * (i % 7) / 6.0f;
  depth.pixels[1] = 0.05f, depth.pixels[2] = 0.95f, depth.pixels[3] = 0.95f;
  std::vector<double> z(50);
  for (int k = 0; k < 50; ++k) z[k] = (k + 0.5) / 50;
  const ValueRange r = DepthColourRange(depth, z);
  EXPECT_NEAR(0.5 * (r.lo + r.hi), 0.5, 0.005);
  EXPECT_NEAR(r.hi - r.lo, 0.05, 1e-3);  // a tenth of the 0.5 m median depth, not the 0.9 m of the strays
  // No surface at all: the volume's depth range.
  const ValueRange none = DepthColourRange(Image{2, 1, {NAN, NAN}}, z);
  EXPECT_DOUBLE_EQ(none.lo, z.front());
  EXPECT_DOUBLE_EQ(none.hi, z.back());
  // Through MakeSurfaceProducts: a plate found at one depth gets the minimum span around it.
  const SurfaceProducts p = MakeSurfaceProducts(PlateVolume(), SurfaceOptions{});
  EXPECT_LT(p.depth_lo_m, PlateVolume().z[25]);
  EXPECT_GT(p.depth_hi_m, PlateVolume().z[25]);
  EXPECT_NEAR(p.depth_hi_m - p.depth_lo_m, 0.1 * PlateVolume().z[25], 1e-6);
}

TEST(Outputs, FailureLeavesNothingBehind) {
  testing::TempDir tmp;
  testing::WriteTextFile(tmp.file("taken"), "a file, not a folder");
  nlohmann::json report = {{"method", "test"}};
  const Status st = WriteReconstruction(tmp.file("taken"), PlateVolume(), SurfaceOptions{}, &report);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("taken"), std::string::npos);
  EXPECT_EQ(testing::ListDir(tmp.path()), std::vector<std::string>{"taken"});
  // An invalid volume: nothing written at all.
  Volume bad = PlateVolume();
  bad.values.pop_back();
  EXPECT_FALSE(WriteReconstruction(tmp.file("new"), bad, SurfaceOptions{}, &report).ok());
  EXPECT_EQ(testing::ListDir(tmp.path()), std::vector<std::string>{"taken"});
}

}  // namespace
}  // namespace umbra::recon
