// `umbra calibrate --kind galvo` on the real galvo folder: both paths fitted, the geometry of every scan
// point written into cal.json, the galvo distance where the lab's transformation puts it and the mapping
// close to the lab's wall points (docs/calibration.md gives the figures and why they differ).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/capture_io.h"
#include "core/json_io.h"
#include "tests/support/test_support.h"

namespace umbra::calibration {
namespace {

TEST(CalibrateGalvo, RealFolderBothPathsIntoCalJson) {
  UMBRA_REQUIRE_SHARED_DATA("galvo-nonconfocal/data_laser.mat");
  testing::TempDir dir;
  const std::string cal = dir.file("cal.json");
  auto r = testing::RunUmbra(
      {"calibrate", "--kind", "galvo", "--in", testing::SharedDataPath("galvo-nonconfocal"), "--out", cal});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = ReadJsonFile(cal);
  ASSERT_TRUE(j.ok()) << j.status().message();
  ASSERT_EQ((*j)["geometry"]["laser_points"].size(), 4096u);
  ASSERT_EQ((*j)["geometry"]["sensor_points"].size(), 4096u);
  for (const char* path : {"laser", "detect"}) {
    const nlohmann::json& g = (*j)["galvo"][path];
    // transformation.mat puts the galvo 2.168 m in front of the wall.
    EXPECT_NEAR(g["model"]["mirror_position"][2].get<double>(), 2.168, 0.03) << path;
    // The two-mirror ray fits the direct returns to about a third of a bin (the single-pivot ray of
    // before left 28 to 32 ps).
    EXPECT_LT(g["rms_residual_ps"].get<double>(), 15.0) << path;
    EXPECT_NEAR(std::abs(g["model"]["gain_x_deg_per_v"].get<double>()), 4.0, 0.6) << path;
  }
  EXPECT_TRUE((*j)["calibrations"].contains("galvo"));
  // `convert --calibration` puts the fitted wall points into the capture, raw counts kept.
  r = testing::RunUmbra({"convert", testing::SharedDataPath("galvo-nonconfocal"), dir.file("calibrated.h5"),
                         "--calibration", cal});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto lab = ReadCapture(testing::SharedDataPath("galvo-nonconfocal"));
  auto calibrated = ReadCapture(dir.file("calibrated.h5"));
  ASSERT_TRUE(lab.ok() && calibrated.ok());
  EXPECT_EQ(calibrated->raw_counts, lab->raw_counts);
  double moved = 0;
  for (int m = 0; m < 4096; ++m) {
    const auto& p = (*j)["geometry"]["laser_points"][m];
    const Eigen::Vector3d fitted(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    EXPECT_LT((calibrated->geometry.laser_points[m] - fitted).norm(), 1e-6) << m;
    moved = std::max(moved, (calibrated->geometry.laser_points[m] - lab->geometry.laser_points[m]).norm());
  }
  EXPECT_GT(moved, 0.01);  // the fit differs from the lab's points by centimetres (docs/calibration.md)
  // A folder without the scans: one error naming what is missing, nothing written.
  r = testing::RunUmbra(
      {"calibrate", "--kind", "galvo", "--in", dir.path(), "--out", dir.file("other.json")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("data_laser.mat"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("other.json")));
}

}  // namespace
}  // namespace umbra::calibration
