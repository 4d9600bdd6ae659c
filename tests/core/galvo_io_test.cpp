// The galvo scan folder reader, on the real recording.
#include <gtest/gtest.h>

#include "core/capture_io.h"
#include "core/mat_file.h"
#include "tests/core/capture_test_files.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

using testing::ExpectSameCapture;
using testing::TempDir;

TEST(RealGalvo, FolderIsAPairListInSerpentineOrderWithExactCounts) {
  UMBRA_REQUIRE_SHARED_DATA("galvo-nonconfocal/data_tuan.mat");
  const std::string folder = testing::SharedDataPath("galvo-nonconfocal");
  auto c = ReadCapture(folder);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(*DetectCaptureFormat(folder), "galvo_nonconfocal");
  EXPECT_EQ(c->geometry.layout, ScanLayout::kPairList);
  EXPECT_EQ(c->num_measurements(), 4096);
  EXPECT_EQ(c->time.bins, 1024);
  EXPECT_DOUBLE_EQ(c->time.bin_width_s, 32e-12);
  EXPECT_TRUE(c->time.includes_wall_legs);
  EXPECT_NEAR(c->time.start_s, 436 * 32e-12, 1e-20);
  ASSERT_EQ(c->acquisition_order.size(), 4096u);
  // Step 64 is row 1 scanned backwards: column 63 first. Row i runs along -y, column j along +x.
  auto m_of = [](int i, int j) { return j * 64 + (63 - i); };
  EXPECT_EQ(c->acquisition_order[0], m_of(0, 0));
  EXPECT_EQ(c->acquisition_order[63], m_of(0, 63));
  EXPECT_EQ(c->acquisition_order[64], m_of(1, 63));
  EXPECT_EQ(c->acquisition_order[127], m_of(1, 0));
  auto counts = ReadMatArray(folder + "/data_tuan.mat", "counts");
  auto lp = ReadMatArray(folder + "/laserpoints.mat", "laserpoints");
  auto dp = ReadMatArray(folder + "/detectpoints.mat", "detectpoints");
  auto vl = ReadMatArray(folder + "/v_laser.mat", "XY_real2");
  ASSERT_TRUE(counts.ok() && lp.ok() && dp.ok() && vl.ok());
  for (int k : {0, 64, 65, 2000, 4095}) {
    const int m = c->acquisition_order[k];
    for (int b : {0, 67, 1023})
      EXPECT_EQ(c->raw_counts[static_cast<size_t>(m) * 1024 + b],
                static_cast<std::uint32_t>(counts->at(k, b)));
    EXPECT_EQ(c->auxiliary.at("galvo_voltage_laser_V").values[2 * m + 1], vl->at(1, k));
  }
  // Geometry: measurement m_of(i, j) has laserpoints(i, j, :) and detectpoints(i, j, :).
  EXPECT_EQ(c->geometry.laser_points[m_of(5, 9)].y(), lp->at(5, 9, 1));
  EXPECT_EQ(c->geometry.sensor_points[m_of(5, 9)].x(), dp->at(5, 9, 0));
  EXPECT_LT(c->geometry.sensor_points[m_of(0, 0)].x(), c->geometry.sensor_points[m_of(0, 63)].x());
  EXPECT_GT(c->geometry.sensor_points[m_of(0, 0)].y(), c->geometry.sensor_points[m_of(63, 0)].y());
  EXPECT_EQ(c->provenance["order"], "serpentine");
  // The galvos sit in front of the wall (z > 0), and the direct return of each laser point lies at its
  // distance: (peak1 + delta_p) bins of 32 ps is the round trip (voltage2coor1.py, with c = 3e8 there).
  EXPECT_GT(c->geometry.laser_origin.z(), 1.0);
  for (int m : {0, 1000, 4095}) {
    const double round_trip = 2 * (c->geometry.laser_points[m] - c->geometry.laser_origin).norm();
    const double peak1 = c->auxiliary.at("peak1_bin").values[m];
    EXPECT_NEAR(round_trip, c->time.path_start_m() + peak1 * c->time.bin_width_m(), 0.02) << m;
  }
  // Native round trip keeps all of it.
  TempDir dir;
  ASSERT_TRUE(WriteCapture(*c, dir.file("g.h5")).ok());
  auto back = ReadCapture(dir.file("g.h5"));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameCapture(*c, *back);
}

}  // namespace
}  // namespace umbra
