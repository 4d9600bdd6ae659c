// The Zaragoza dataset reader, on files made here with HDF5.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/capture_io.h"
#include "tests/core/capture_test_files.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;
using testing::WriteZaragoza;

TEST(ZaragozaRead, BothAxisOrdersGiveTheSameCapture) {
  TempDir dir;
  for (bool column_major : {false, true})
    for (bool attribute : {true, false}) {
      SCOPED_TRACE(::testing::Message() << "column_major " << column_major << " attribute " << attribute);
      const std::string path = dir.file("z.hdf5");
      WriteZaragoza(path, column_major, attribute);
      auto c = ReadCapture(path);
      ASSERT_TRUE(c.ok()) << c.status().ToString();
      EXPECT_EQ(*DetectCaptureFormat(path), "zaragoza");
      EXPECT_EQ(c->geometry.layout, ScanLayout::kConfocalGrid);
      EXPECT_EQ(c->geometry.sensor_grid, (GridSize{4, 2}));
      EXPECT_TRUE(c->time.includes_wall_legs);
      EXPECT_NEAR(c->time.path_start_m(), 1.5, 1e-12);
      EXPECT_NEAR(c->time.bin_width_m(), 0.0012, 1e-15);
      // Measurement (sx=2, sy=1) = 5: bounces summed: (2100 + t) + (2110 + t).
      EXPECT_FLOAT_EQ(c->histogram(5)[3], 2100 + 3 + 2110 + 3);
      EXPECT_NEAR(c->geometry.sensor_points[5].x(), 0.2, 1e-6);
      EXPECT_NEAR(c->geometry.sensor_points[5].y(), 0.2, 1e-6);
      fs::remove(path);
    }
}

}  // namespace
}  // namespace umbra
