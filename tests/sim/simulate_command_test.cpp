#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/capture_io.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

using umbra::testing::ListDir;
using umbra::testing::RunUmbra;
using umbra::testing::TempDir;

const std::vector<std::string> kSmall = {"--grid",         "8x8", "--wall-size",  "1",    "--bins", "128",
                                         "--bin-width-ps", "40",  "--t-start-ps", "2500", "--quiet"};

std::vector<std::string> Args(std::vector<std::string> head) {
  head.insert(head.end(), kSmall.begin(), kSmall.end());
  return head;
}

TEST(SimulateCommand, NoiselessWritesExpectedHistogramsScaledToPhotons) {
  TempDir dir;
  const auto r = RunUmbra(Args(
      {"simulate", "--scene", "builtin:T", "--noiseless", "--photons", "1e4", "--out", dir.file("c.h5")}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto c = ReadCapture(dir.file("c.h5"));
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->num_measurements(), 64);
  EXPECT_EQ(c->time.bins, 128);
  EXPECT_FALSE(c->has_raw_counts());
  double total = 0;
  for (float v : c->histograms) total += v;
  EXPECT_NEAR(total / 64, 1e4, 1.0);
  ASSERT_TRUE(c->sensor_model.has_value());
  EXPECT_EQ(c->sensor_model->irf.sigma_ps, 0.0);  // perfect detector without --sensor
  EXPECT_EQ(c->provenance.value("scene", ""), "builtin:T");
  EXPECT_NE(c->scene_info.find("builtin:T"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir.file("c_streak.png")));
}

TEST(SimulateCommand, NoisyCountsAreReproducibleForASeed) {
  TempDir dir;
  testing::WriteTextFile(
      dir.file("sensor.json"),
      R"({"irf": {"model": "gaussian", "sigma_ps": 50}, "background_counts_per_bin": 0.2})");
  for (const char* name : {"a.h5", "b.h5"}) {
    const auto r =
        RunUmbra(Args({"simulate", "--scene", "builtin:plate", "--tilt", "20", "--sensor",
                       dir.file("sensor.json"), "--seed", "42", "--photons", "500", "--out", dir.file(name),
                       "--streak-png", dir.file(std::string(name) + ".png"), "--streak-row", "3"}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  auto a = ReadCapture(dir.file("a.h5")), b = ReadCapture(dir.file("b.h5"));
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_TRUE(a->has_raw_counts());
  EXPECT_EQ(a->raw_counts, b->raw_counts);
  EXPECT_EQ(a->provenance.value("seed", -1), 42);
  ASSERT_TRUE(a->sensor_model.has_value());
  EXPECT_EQ(a->sensor_model->irf.sigma_ps, 50.0);
  EXPECT_EQ(a->sensor_model->background_counts_per_bin, 0.2);
  EXPECT_TRUE(std::filesystem::exists(dir.file("a.h5.png")));
}

TEST(SimulateCommand, NonConfocalLaserGrid) {
  TempDir dir;
  const auto r = RunUmbra(Args({"simulate", "--scene", "builtin:sphere", "--scene-size", "0.3",
                                "--laser-grid", "2x2", "--noiseless", "--out", dir.file("nc.h5"), "--json"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["measurements"], 256) << r.out;
  auto c = ReadCapture(dir.file("nc.h5"));
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->geometry.layout, ScanLayout::kLaserSensorGrids);
  EXPECT_EQ(c->geometry.laser_points.size(), 4u);
}

TEST(SimulateCommand, BadInputFailsCleanly) {
  TempDir dir;
  auto r = RunUmbra(Args({"simulate", "--scene", dir.file("missing.ply"), "--out", dir.file("x.h5")}));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("missing.ply"), std::string::npos) << r.err;
  r = RunUmbra({"simulate", "--scene", "builtin:T", "--grid", "3y3", "--out", dir.file("x.h5")});
  EXPECT_EQ(r.exit_code, 2);  // a grid that does not parse: bad usage
  EXPECT_NE(r.err.find("--grid"), std::string::npos) << r.err;
  testing::WriteTextFile(dir.file("bad.json"), R"({"dead_time_ns": "long"})");
  r = RunUmbra(Args(
      {"simulate", "--scene", "builtin:T", "--sensor", dir.file("bad.json"), "--out", dir.file("x.h5")}));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad.json"), std::string::npos) << r.err;
  r = RunUmbra({"simulate", "--out", dir.file("x.h5")});  // --scene is required: usage error
  EXPECT_EQ(r.exit_code, 2);
  const auto files = ListDir(dir.path());
  for (const auto& f : files) EXPECT_EQ(f.find("x"), std::string::npos) << f;
}

}  // namespace
}  // namespace umbra
