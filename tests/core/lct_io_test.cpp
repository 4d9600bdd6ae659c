// The LCT .mat reader: MATLAB v7.3 made here with HDF5, and the real LCT recordings.
#include <gtest/gtest.h>

#include "core/capture_io.h"
#include "core/mat_file.h"
#include "tests/core/capture_test_files.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

using testing::TempDir;
using testing::WriteLctV73;

TEST(LctRead, V73ThroughHdf5MapsDim1ToXAndDim2ToYDown) {
  TempDir dir;
  const std::string path = dir.file("lct73.mat");
  WriteLctV73(path, {4, 3, 5});
  auto c = ReadCapture(path);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->geometry.sensor_grid, (GridSize{4, 3}));
  EXPECT_EQ(c->time.bins, 5);
  EXPECT_NEAR(c->geometry.sensor_points[0].x(), -0.25 + 0.5 / 8, 1e-12);
  // measurement (ix, iy) holds rect_data(ix, ny-1-iy, t), column-major values i + 4 (j + 3 t).
  const int ix = 2, iy = 0, t = 4;
  EXPECT_EQ(c->raw_counts[(ix * 3 + iy) * 5 + t],
            static_cast<std::uint32_t>((ix + 4 * ((3 - 1 - iy) + 3 * t)) % 251));
  CaptureReadOptions o;
  o.bin_width_ps = 16;
  auto c16 = ReadCapture(path, o);
  ASSERT_TRUE(c16.ok());
  EXPECT_DOUBLE_EQ(c16->time.bin_width_s, 16e-12);
}

// ---- Real recordings
// ---------------------------------------------------------------------------------------

TEST(RealLct, ExitSignShapesWidthTimeAxisAndExactCounts) {
  UMBRA_REQUIRE_SHARED_DATA("lct/data_exit_sign.mat");
  const std::string path = testing::SharedDataPath("lct/data_exit_sign.mat");
  auto c = ReadCapture(path);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->geometry.layout, ScanLayout::kConfocalGrid);
  EXPECT_EQ(c->geometry.sensor_grid, (GridSize{64, 64}));
  EXPECT_EQ(c->time.bins, 2048);
  EXPECT_DOUBLE_EQ(c->time.bin_width_s, 4e-12);
  EXPECT_EQ(c->time.start_s, 0.0);
  EXPECT_FALSE(c->time.includes_wall_legs);
  // width 0.40 is half the side: centres span +-(0.4 - 0.8/128).
  EXPECT_NEAR(c->geometry.sensor_points.front().x(), -0.39375, 1e-12);
  EXPECT_NEAR(c->geometry.sensor_points.back().y(), 0.39375, 1e-12);
  ASSERT_TRUE(c->has_raw_counts());
  auto raw = ReadMatArray(path, "rect_data");
  ASSERT_TRUE(raw.ok());
  for (int ix : {0, 17, 63})
    for (int iy : {0, 40, 63})
      for (int t : {0, 333, 2047}) {
        const int m = ix * 64 + iy;
        EXPECT_EQ(c->raw_counts[static_cast<size_t>(m) * 2048 + t],
                  static_cast<std::uint32_t>(raw->at(ix, 63 - iy, t)));
        EXPECT_EQ(c->histograms[static_cast<size_t>(m) * 2048 + t],
                  static_cast<float>(raw->at(ix, 63 - iy, t)));
      }
}

TEST(RealLct, ResolutionChartHasItsWidth) {
  const std::pair<const char*, double> kFiles[] = {{"lct/data_resolution_chart_40cm.mat", 0.20}};
  for (const auto& [file, width] : kFiles) {
    UMBRA_REQUIRE_SHARED_DATA(file);
    auto c = ReadCapture(testing::SharedDataPath(file));
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    EXPECT_NEAR(c->provenance["wall_size_m"].get<double>(), 2 * width, 1e-12);
    EXPECT_NEAR(c->geometry.sensor_points.back().x(), width - width / 64, 1e-12);
    EXPECT_EQ(c->time.bins, 2048);
  }
}

}  // namespace
}  // namespace umbra
