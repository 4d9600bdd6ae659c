// `umbra info` and `umbra convert` end to end on the real recordings and on bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "core/capture_io.h"
#include "core/internal/hdf5_file.h"
#include "core/mesh_io.h"
#include "core/version.h"
#include "core/volume_io.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

namespace fs = std::filesystem;
using testing::RunUmbra;
using testing::TempDir;

void ExpectCleanFailure(const testing::CommandResult& r, const std::string& file) {
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
  // One line, and no HDF5 or matio diagnostics around it.
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_EQ(r.err.find("HDF5-DIAG"), std::string::npos);
}

TEST(Cli, VersionIsTheProjectVersionFromCMake) {
  EXPECT_TRUE(std::regex_match(UmbraVersion(), std::regex(R"(\d+\.\d+\.\d+)"))) << UmbraVersion();
  auto r = RunUmbra({"--version"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, std::string("umbra ") + UmbraVersion() + "\n");
}

TEST(CliInfo, LctFileAsJson) {
  UMBRA_REQUIRE_SHARED_DATA("lct/data_exit_sign.mat");
  auto r = RunUmbra({"info", "--json", testing::SharedDataPath("lct/data_exit_sign.mat")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "lct_mat");
  EXPECT_EQ(j["layout"], "confocal_grid");
  EXPECT_EQ(j["sensor_grid"], nlohmann::json({64, 64}));
  EXPECT_EQ(j["bins"], 2048);
  EXPECT_DOUBLE_EQ(j["bin_width_ps"].get<double>(), 4.0);
  EXPECT_EQ(j["includes_wall_legs"], false);
  EXPECT_EQ(j["raw_counts"], true);
  EXPECT_GT(j["total_counts"].get<double>(), 1e7);
  EXPECT_NEAR(j["wall_extent_m"]["x"][1].get<double>(), 0.39375, 1e-9);
}

TEST(CliConvert, GalvoFolderToNativeAndInfo) {
  UMBRA_REQUIRE_SHARED_DATA("galvo-nonconfocal/data_tuan.mat");
  TempDir dir;
  const std::string out = dir.file("galvo.h5");
  auto r = RunUmbra({"convert", "--json", testing::SharedDataPath("galvo-nonconfocal"), out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto info = RunUmbra({"info", "--json", out});
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const auto j = nlohmann::json::parse(info.out);
  EXPECT_EQ(j["format"], "native");
  EXPECT_EQ(j["layout"], "pair_list");
  EXPECT_EQ(j["acquisition_order"], "serpentine");
  EXPECT_EQ(j["measurements"], 4096);
  EXPECT_DOUBLE_EQ(j["bin_width_ps"].get<double>(), 32.0);
  EXPECT_EQ(j["includes_wall_legs"], true);
  EXPECT_TRUE(j["auxiliary"].contains("galvo_voltage_laser_V"));
  EXPECT_EQ(j["provenance"]["source_format"], "galvo_nonconfocal_mat");
}

TEST(CliConvert, MatlabV73LctWithBinWidthOption) {
  TempDir dir;
  {
    // A small LCT capture in MATLAB v7.3 layout (HDF5, dimensions reversed).
    auto f = h5::File::Create(dir.file("lct.mat"));
    ASSERT_TRUE(f.ok());
    std::vector<std::uint16_t> rect(4 * 4 * 16, 3);
    ASSERT_TRUE(f->Write("rect_data", {16, 4, 4}, rect).ok());
    ASSERT_TRUE(f->WriteStringAttribute("rect_data", "MATLAB_class", "uint16").ok());
    const double width = 0.5;
    ASSERT_TRUE(f->Write("width", {1, 1}, &width).ok());
  }
  auto r = RunUmbra({"convert", "--json", dir.file("lct.mat"), dir.file("c.h5"), "--bin-width-ps", "8"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["bin_width_ps"].get<double>(), 8.0);
  EXPECT_EQ(j["input_format"], "lct_mat");
  EXPECT_DOUBLE_EQ(j["total_counts"].get<double>(), 3.0 * 256);
  auto c = ReadCapture(dir.file("c.h5"));
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_DOUBLE_EQ(c->time.bin_width_s, 8e-12);
  EXPECT_NEAR(c->geometry.sensor_points.back().x(), 0.375, 1e-12);
}

TEST(CliConvert, TalOnlyDropsTheUmbraGroupAndKeepsExactCounts) {
  TempDir dir;
  Capture c = Capture::Zeros(ScanGeometry::ConfocalGrid({4, 3}, 0.5), TimeAxis{9, 16e-12, 0.0, false});
  c.raw_counts.resize(c.histograms.size());
  for (size_t i = 0; i < c.raw_counts.size(); ++i) c.raw_counts[i] = static_cast<std::uint32_t>(i % 7);
  c.HistogramsFromRawCounts();
  c.provenance = {{"software", "umbra test"}};
  ASSERT_TRUE(WriteCapture(c, dir.file("native.h5")).ok());
  auto r = RunUmbra({"convert", "--json", "--tal-only", dir.file("native.h5"), dir.file("tal.h5")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["output_format"], "tal");
  auto f = h5::File::OpenReadOnly(dir.file("tal.h5"));
  ASSERT_TRUE(f.ok());
  EXPECT_FALSE(f->Has("umbra"));
  EXPECT_FALSE(f->HasAttribute("/", "umbra"));
  EXPECT_EQ(f->Info("H")->type_class, H5T_INTEGER);
  auto back = ReadCapture(dir.file("tal.h5"));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->geometry.layout, ScanLayout::kConfocalGrid);
  EXPECT_EQ(back->raw_counts, c.raw_counts);
  EXPECT_EQ(back->histograms, c.histograms);
  EXPECT_NEAR(back->time.bin_width_s, 16e-12, 1e-24);
}

// --to lct-mat writes O'Toole's layout, which core's LCT reader reads back: the same counts at the same
// points (the bin width is not in the format: --bin-width-ps gives it back).
TEST(CliConvert, ToLctMatRoundTripsThroughTheLctReader) {
  TempDir dir;
  Capture c = Capture::Zeros(ScanGeometry::ConfocalGrid({4, 3}, 0.5), TimeAxis{9, 16e-12, 0.0, false});
  c.raw_counts.resize(c.histograms.size());
  for (size_t i = 0; i < c.raw_counts.size(); ++i)
    c.raw_counts[i] = static_cast<std::uint32_t>(i * 7919 % 1000);
  c.HistogramsFromRawCounts();
  ASSERT_TRUE(WriteCapture(c, dir.file("native.h5")).ok());
  auto r = RunUmbra({"convert", "--json", "--to", "lct-mat", dir.file("native.h5"), dir.file("lct.mat")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["output_format"], "lct_mat");
  EXPECT_EQ(*DetectCaptureFormat(dir.file("lct.mat")), "lct_mat");
  CaptureReadOptions o;
  o.bin_width_ps = 16;
  auto back = ReadCapture(dir.file("lct.mat"), o);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->geometry.sensor_grid, c.geometry.sensor_grid);
  for (size_t i = 0; i < c.geometry.sensor_points.size(); ++i)
    EXPECT_LT((back->geometry.sensor_points[i] - c.geometry.sensor_points[i]).norm(), 1e-12) << i;
  EXPECT_EQ(back->raw_counts, c.raw_counts);
  EXPECT_EQ(back->time.bin_width_s, c.time.bin_width_s);
  // What the format cannot hold is refused with the reason, and nothing is written.
  Capture single = Capture::Zeros(ScanGeometry::SingleLaserGrid({0, 0, 0}, {4, 3}, 0.5), c.time);
  ASSERT_TRUE(WriteCapture(single, dir.file("single.h5")).ok());
  auto refused = RunUmbra({"convert", "--to", "lct-mat", dir.file("single.h5"), dir.file("single.mat")});
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find("only confocal grids"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(dir.file("single.mat")));
}

TEST(CliInfo, MeshVolumeAndSeveralFiles) {
  TempDir dir;
  Mesh m;
  m.vertices = {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
  m.faces = {{0, 1, 2}};
  ASSERT_TRUE(WritePly(m, dir.file("m.ply")).ok());
  auto r = RunUmbra({"info", "--json", dir.file("m.ply"), dir.file("m.ply")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // One object per line and file (JSON Lines).
  std::istringstream lines(r.out);
  std::string line;
  int objects = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    ASSERT_TRUE(j.is_object()) << line;
    EXPECT_EQ(j["faces"], 1);
    ++objects;
  }
  EXPECT_EQ(objects, 2) << r.out;
  auto human = RunUmbra({"info", dir.file("m.ply")});
  EXPECT_NE(human.out.find("vertices: 3"), std::string::npos) << human.out;
  ASSERT_TRUE(WriteVolume(Volume::Zeros({-1, 1, -1, 1, 0.5, 1.5}, 4, 3, 2), dir.file("volume.h5")).ok());
  auto vol = RunUmbra({"info", "--json", dir.file("volume.h5")});
  ASSERT_EQ(vol.exit_code, 0) << vol.err;
  EXPECT_EQ(nlohmann::json::parse(vol.out)["voxels"], nlohmann::json({4, 3, 2}));
}

TEST(CliBadInput, OneLineExitOneNoOutputLeft) {
  TempDir dir;
  const std::string out_dir = dir.file("out");
  fs::create_directory(out_dir);
  testing::WriteTextFile(dir.file("empty.h5"), "");
  testing::WriteTextFile(dir.file("junk.mat"), "MATLAB 5.0 MAT-file, truncated");
  for (const std::string& in : {dir.file("empty.h5"), dir.file("junk.mat"), dir.file("missing.h5")}) {
    SCOPED_TRACE(in);
    ExpectCleanFailure(RunUmbra({"info", in}), fs::path(in).filename().string());
    ExpectCleanFailure(RunUmbra({"convert", in, out_dir + "/c.h5"}), fs::path(in).filename().string());
    EXPECT_TRUE(testing::ListDir(out_dir).empty());
  }
  if (!testing::SharedDataPath("lct/data_s_u.mat").empty()) {
    ExpectCleanFailure(RunUmbra({"convert", testing::SharedDataPath("lct/data_s_u.mat"), out_dir + "/c.h5",
                                 "--plan", dir.file("plan.json")}),
                       "data_s_u.mat");
    // Output folder missing: the error names the output.
    ExpectCleanFailure(
        RunUmbra({"convert", testing::SharedDataPath("lct/data_s_u.mat"), dir.file("no/such/c.h5")}), "c.h5");
    EXPECT_TRUE(testing::ListDir(out_dir).empty());
  }
  EXPECT_EQ(RunUmbra({"convert", "a", "b", "--length-unit", "mm"}).exit_code, 2);
  EXPECT_EQ(RunUmbra({"convert", "a"}).exit_code, 2);
}

}  // namespace
}  // namespace umbra
