// The phasor field .mat reader, on files made here with libmatio.
#include <gtest/gtest.h>

#include "core/capture_io.h"
#include "core/units.h"
#include "tests/core/capture_test_files.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

using testing::TempDir;
using testing::WritePhasorV5;

TEST(PhasorRead, MetresAndCentimetresAreDetected) {
  TempDir dir;
  for (double scale : {1.0, 100.0}) {
    const std::string path = dir.file(scale == 1.0 ? "m.mat" : "cm.mat");
    WritePhasorV5(path, scale);
    auto c = ReadCapture(path);
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    EXPECT_EQ(*DetectCaptureFormat(path), "phasor_mat");
    EXPECT_EQ(c->geometry.layout, ScanLayout::kSensorList);
    EXPECT_EQ(c->num_measurements(), 4);
    EXPECT_EQ(c->time.bins, 6);
    EXPECT_NEAR(c->geometry.sensor_points[3].x(), 0.25, 1e-12);  // metres either way
    EXPECT_NEAR(c->geometry.laser_points[0].x(), 0.1, 1e-12);
    EXPECT_NEAR(c->time.bin_width_m(), 0.003, 1e-12);
    EXPECT_NEAR(c->time.path_start_m(), 0.5, 1e-12);
    EXPECT_EQ(c->provenance["length_unit"], scale == 1.0 ? "m" : "cm");
    ASSERT_TRUE(c->has_raw_counts());
    EXPECT_EQ(c->raw_counts[2 * 6 + 5], 25u);  // point 2, bin 5
  }
  // Stated unit wins over detection.
  CaptureReadOptions cm;
  cm.length_unit = "cm";
  auto forced = ReadCapture(dir.file("m.mat"), cm);
  ASSERT_TRUE(forced.ok());
  EXPECT_NEAR(forced->geometry.sensor_points[3].x(), 0.0025, 1e-12);
}

}  // namespace
}  // namespace umbra
