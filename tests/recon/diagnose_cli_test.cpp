// `umbra diagnose` end to end on a capture with a concealed background, and on bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/capture_io.h"
#include "core/json_io.h"
#include "core/mesh_io.h"
#include "tests/recon/concealed_capture.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

namespace fs = std::filesystem;

TEST(DiagnoseCli, WritesTheReportTheImagesAndThePredictions) {
  testing::TempDir dir;
  testing::ConcealedCase c;
  c.extra_background = 1.0;
  auto cc = testing::MakeConcealedCapture(c);
  ASSERT_TRUE(cc.ok()) << cc.status().message();
  ASSERT_TRUE(WriteCapture(cc->capture, dir.file("c.h5")).ok());
  ASSERT_TRUE(WritePly(cc->scene, dir.file("plate.ply")).ok());
  const auto r = testing::RunUmbra({"diagnose", "--in", dir.file("c.h5"), "--scene", dir.file("plate.ply"),
                                    "--out", dir.file("out"), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f :
       {"report.json", "report.md", "residual_streak.png", "residual_map.png", "residual_vs_time.png",
        "residual_streak_after.png", "predicted_before.h5", "predicted_after.h5"})
    EXPECT_TRUE(fs::exists(dir.file(std::string("out/") + f))) << f;
  auto report = ReadJsonFile(dir.file("out/report.json"));
  ASSERT_TRUE(report.ok());
  ASSERT_EQ((*report)["verdict"].size(), 1u) << report->dump(1);
  EXPECT_EQ((*report)["verdict"][0], "background");
  bool found = false;
  for (const auto& e : (*report)["effects"]) {
    for (const char* key : {"name", "params", "deviance_before", "deviance_after", "delta_bic", "accepted"})
      EXPECT_TRUE(e.contains(key)) << key;
    if (e["name"] == "background") {
      found = true;
      EXPECT_TRUE(e["accepted"].get<bool>());
      EXPECT_LT(e["deviance_after"].get<double>(), e["deviance_before"].get<double>());
      EXPECT_EQ(e["params"]["extra_counts_per_bin"]["unit"], "counts/bin");
    }
  }
  EXPECT_TRUE(found);
  // The predictions are captures of the input's shape; the fitted one is closer to the data.
  auto before = ReadCapture(dir.file("out/predicted_before.h5"));
  auto after = ReadCapture(dir.file("out/predicted_after.h5"));
  ASSERT_TRUE(before.ok() && after.ok());
  ASSERT_EQ(after->histograms.size(), cc->capture.histograms.size());
  double sum_before = 0, sum_after = 0, sum_data = 0;
  for (size_t i = 0; i < after->histograms.size(); ++i) {
    sum_before += before->histograms[i];
    sum_after += after->histograms[i];
    sum_data += cc->capture.histograms[i];
  }
  EXPECT_LT(std::abs(sum_after - sum_data), std::abs(sum_before - sum_data) + 1e-6 * sum_data);
  const std::string md = testing::ReadTextFile(dir.file("out/report.md"));
  EXPECT_NE(md.find("background"), std::string::npos);
  EXPECT_NE(md.find("residual_map.png"), std::string::npos);
}

TEST(DiagnoseCli, BadInputFailsCleanlyAndWritesNothing) {
  testing::TempDir dir;
  auto none = testing::RunUmbra({"diagnose", "--in", dir.file("missing.h5"), "--out", dir.file("out")});
  EXPECT_EQ(none.exit_code, 2) << "no --scene nor --recon is bad usage: " << none.err;
  auto missing = testing::RunUmbra({"diagnose", "--in", dir.file("missing.h5"), "--scene",
                                    dir.file("none.ply"), "--out", dir.file("out")});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("missing.h5"), std::string::npos) << missing.err;
  auto no_surface = testing::RunUmbra(
      {"diagnose", "--in", dir.file("missing.h5"), "--recon", dir.path(), "--out", dir.file("out")});
  EXPECT_EQ(no_surface.exit_code, 1);
  EXPECT_FALSE(fs::exists(dir.file("out")));
}

}  // namespace
}  // namespace umbra
