// `umbra reconstruct` and `umbra evaluate` end to end on a rendered capture, on bad input, and on the real
// LCT exit-sign recording.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/capture_io.h"
#include "core/exr_io.h"
#include "core/json_io.h"
#include "core/median.h"
#include "core/mesh_io.h"
#include "sim/scenes.h"
#include "sim/transient_renderer.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

namespace fs = std::filesystem;

// A rendered plate capture and its mesh in `dir`.
void WritePlate(const testing::TempDir& dir) {
  auto mesh = sim::MakeScene("builtin:plate", {.depth_m = 0.5, .size_m = 0.3});
  ASSERT_TRUE(mesh.ok());
  Capture c;
  c.geometry = ScanGeometry::ConfocalGrid({24, 24}, 0.6);
  c.time = TimeAxis{256, PicosecondsToSeconds(32), 0.0, false};
  ASSERT_TRUE(sim::RenderTransients(*mesh, sim::RenderOptions{}, &c).ok());
  ASSERT_TRUE(WriteCapture(c, dir.file("plate.h5")).ok());
  ASSERT_TRUE(WritePly(*mesh, dir.file("plate.ply")).ok());
}

TEST(ReconstructCli, SurfaceIsosurfaceWritesTheMarchingCubesMesh) {
  testing::TempDir dir;
  WritePlate(dir);
  const auto r = testing::RunUmbra({"reconstruct", "--method", "lct", "--in", dir.file("plate.h5"), "--out",
                                    dir.file("out"), "--surface", "isosurface", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report = nlohmann::json::parse(testing::ReadTextFile(dir.file("out/report.json")));
  EXPECT_EQ(report["surface"]["mesh"], "isosurface");
  auto mesh = ReadMesh(dir.file("out/surface.ply"));
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  ASSERT_GT(mesh->num_faces(), 0);
  // The faces that look at the wall lie on the plate (0.5 m), within two bins (4.8 mm each).
  std::vector<double> front;
  for (int f = 0; f < mesh->num_faces(); ++f)
    if (mesh->face_normal(f).z() < -0.9) front.push_back(mesh->vertices[mesh->faces[f][0]].z());
  ASSERT_FALSE(front.empty());
  EXPECT_NEAR(Median(front), 0.5, 0.0096);
  const auto bad = testing::RunUmbra({"reconstruct", "--method", "lct", "--in", dir.file("plate.h5"), "--out",
                                      dir.file("bad"), "--surface", "voxels", "--quiet"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_FALSE(fs::exists(dir.file("bad")));
}

TEST(ReconstructCli, WritesTheFilesAndEvaluateScoresThem) {
  testing::TempDir dir;
  WritePlate(dir);
  const auto r = testing::RunUmbra({"reconstruct", "--method", "lct", "--in", dir.file("plate.h5"), "--out",
                                    dir.file("out"), "--json", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["method"], "lct");
  for (const char* f : {"volume.h5", "surface.ply", "depth.exr", "depth.png", "mip.png", "report.json"})
    EXPECT_TRUE(fs::exists(dir.file("out") + "/" + f)) << f;
  const auto report = nlohmann::json::parse(testing::ReadTextFile(dir.file("out/report.json")));
  EXPECT_EQ(report["method"], "lct");
  EXPECT_TRUE(report["parameters"].contains("snr"));
  EXPECT_GT(report["timings_s"]["total"].get<double>(), 0.0);

  const auto e = testing::RunUmbra({"evaluate", "--recon", dir.file("out"), "--truth", dir.file("plate.ply"),
                                    "--out", dir.file("m.json"), "--json"});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const auto m = nlohmann::json::parse(testing::ReadTextFile(dir.file("m.json")));
  EXPECT_GE(m["coverage"].get<double>(), 0.8);
  EXPECT_LT(m["median_abs_depth_error_m"].get<double>(), 0.005);
  EXPECT_TRUE(fs::exists(dir.file("m.png")));
}

TEST(ReconstructCli, BadInputFailsCleanly) {
  testing::TempDir dir;
  const auto missing = testing::RunUmbra(
      {"reconstruct", "--method", "fk", "--in", dir.file("nope.h5"), "--out", dir.file("out"), "--quiet"});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("nope.h5"), std::string::npos) << missing.err;
  testing::WriteTextFile(dir.file("junk.h5"), "not a capture");
  const auto junk = testing::RunUmbra(
      {"reconstruct", "--method", "lct", "--in", dir.file("junk.h5"), "--out", dir.file("out"), "--quiet"});
  EXPECT_EQ(junk.exit_code, 1);
  const auto method = testing::RunUmbra(
      {"reconstruct", "--method", "magic", "--in", dir.file("junk.h5"), "--out", dir.file("out"), "--quiet"});
  EXPECT_EQ(method.exit_code, 2);  // bad usage
  EXPECT_NE(method.err.find("magic"), std::string::npos);
  const auto volume = testing::RunUmbra({"reconstruct", "--method", "bp", "--in", dir.file("junk.h5"),
                                         "--out", dir.file("out"), "--volume", "1,2,3", "--quiet"});
  EXPECT_EQ(volume.exit_code, 2);
  EXPECT_EQ(testing::ListDir(dir.path()), std::vector<std::string>{"junk.h5"});
}

TEST(ReconstructCli, RealExitSignAtItsDepth) {
  UMBRA_REQUIRE_SHARED_DATA("lct/data_exit_sign.mat");
  testing::TempDir dir;
  const auto r = testing::RunUmbra({"reconstruct", "--method", "lct", "--in",
                                    testing::SharedDataPath("lct/data_exit_sign.mat"), "--out",
                                    dir.file("out"), "--downsample", "4", "--gate", "0.72", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto depth = ReadExr(dir.file("out/depth.exr"));
  ASSERT_TRUE(depth.ok());
  std::vector<float> z;
  for (float v : depth->pixels)
    if (!std::isnan(v)) z.push_back(v);
  ASSERT_GT(z.size(), 100u);
  EXPECT_NEAR(Median(z), 0.8, 0.15);
}

TEST(ReconstructCli, RealExitSignWithNoOptionsByEveryMethod) {
  // What a new user types: no gate, no window, no SNR. The sign board is at 0.77-0.86 m.
  UMBRA_REQUIRE_SHARED_DATA("lct/data_exit_sign.mat");
  testing::TempDir dir;
  for (const std::string method : {"bp", "fbp", "lct", "fk", "phasor"}) {
    const auto r = testing::RunUmbra({"reconstruct", "--method", method, "--in",
                                      testing::SharedDataPath("lct/data_exit_sign.mat"), "--out",
                                      dir.file(method), "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto depth = ReadExr(dir.file(method + "/depth.exr"));
    ASSERT_TRUE(depth.ok());
    std::vector<float> z;
    for (float v : depth->pixels)
      if (!std::isnan(v)) z.push_back(v);
    ASSERT_GT(z.size(), 400u) << method;
    size_t on = 0;
    for (float v : z) on += v > 0.74 && v < 0.89;
    EXPECT_GT(static_cast<double>(on) / z.size(), 0.95) << method;
    auto report = ReadJsonFile(dir.file(method + "/report.json"));
    ASSERT_TRUE(report.ok());
    EXPECT_EQ((*report)["used"]["gate"], "auto") << method;
  }
}

TEST(ReconstructCli, RealGalvoWallByLctAndFkWithNoOptions) {
  // The galvo wall is within 3 cm of z = 0: the midpoint cube projects its points onto the plane and
  // corrects each path by their heights. Letters "A" at 1.30-1.35 m and "2" at 1.50-1.60 m.
  UMBRA_REQUIRE_SHARED_DATA("galvo-nonconfocal/data_tuan.mat");
  testing::TempDir dir;
  for (const std::string method : {"lct", "fk"}) {
    const auto r = testing::RunUmbra({"reconstruct", "--method", method, "--in",
                                      testing::SharedDataPath("galvo-nonconfocal"), "--out", dir.file(method),
                                      "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto report = ReadJsonFile(dir.file(method + "/report.json"));
    ASSERT_TRUE(report.ok());
    const nlohmann::json& heights = (*report)["used"]["cube"]["wall_heights"];
    EXPECT_TRUE(heights["corrected_to_first_order"].get<bool>()) << method;
    EXPECT_GT(heights["max_abs_height_m"].get<double>(), 0.02) << method;
    auto depth = ReadExr(dir.file(method + "/depth.exr"));
    ASSERT_TRUE(depth.ok());
    std::vector<float> z;
    for (float v : depth->pixels)
      if (!std::isnan(v)) z.push_back(v);
    ASSERT_GT(z.size(), 100u) << method;
    EXPECT_GT(Median(z), 1.25) << method;
    EXPECT_LT(Median(z), 1.65) << method;
  }
}

TEST(ReconstructCli, NoAutoGateKeepsTheDirectReturn) {
  UMBRA_REQUIRE_SHARED_DATA("lct/data_exit_sign.mat");
  testing::TempDir dir;
  const auto r = testing::RunUmbra({"reconstruct", "--method", "phasor", "--in",
                                    testing::SharedDataPath("lct/data_exit_sign.mat"), "--out",
                                    dir.file("out"), "--no-auto-gate", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto report = ReadJsonFile(dir.file("out/report.json"));
  ASSERT_TRUE(report.ok());
  EXPECT_EQ((*report)["used"]["gate"], "none");
  EXPECT_EQ((*report)["used"]["gated_bins"], 0);
  // The wall's own return is then the brightest thing: the surface lies at the wall, not on the sign.
  EXPECT_LT((*report)["surface"]["depth_range_m"][0].get<double>(), 0.1);
}

TEST(InfoCli, SaysWhereTheDirectReturnAndTheSignalAre) {
  UMBRA_REQUIRE_SHARED_DATA("lct/data_exit_sign.mat");
  const auto r = testing::RunUmbra({"info", testing::SharedDataPath("lct/data_exit_sign.mat"), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& p = j["time_profile"];
  EXPECT_TRUE(p["direct_return"]["found"].get<bool>());
  EXPECT_LT(p["direct_return"]["peak_path_m"].get<double>(), 0.01);  // rectified: t = 0 at the wall
  EXPECT_TRUE(p["signal"]["found"].get<bool>());
  const double peak_depth = p["signal"]["peak_depth_m"].get<double>();
  EXPECT_GT(peak_depth, 0.77);
  EXPECT_LT(peak_depth, 0.9);
  EXPECT_LT(p["direct_return"]["gate_end_path_m"].get<double>(), 2 * 0.77);
}

}  // namespace
}  // namespace umbra
