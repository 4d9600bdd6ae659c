// core/png_io.h: colour maps, NaN, pixels that read back, and bad input that writes nothing.
#include "core/png_io.h"

#include <gtest/gtest.h>
#include <matio.h>
#include <png.h>

#include <cmath>
#include <cstring>

#include "tests/core/io_test_util.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

using testing::TempDir;

struct Png {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};
Png ReadPngForTest(const std::string& path) {
  png_image image;
  std::memset(&image, 0, sizeof(image));
  image.version = PNG_IMAGE_VERSION;
  Png out;
  if (!png_image_begin_read_from_file(&image, path.c_str())) return out;
  image.format = PNG_FORMAT_RGB;
  out.rgb.resize(PNG_IMAGE_SIZE(image));
  png_image_finish_read(&image, nullptr, out.rgb.data(), 0, nullptr);
  out.width = static_cast<int>(image.width);
  out.height = static_cast<int>(image.height);
  return out;
}

TEST(PngIo, ColourMapsAndNan) {
  EXPECT_EQ(ColormapRgb(Colormap::kGray, 0.0), (Rgb8{0, 0, 0}));
  EXPECT_EQ(ColormapRgb(Colormap::kGray, 5.0), (Rgb8{255, 255, 255}));  // clamped to the top
  EXPECT_EQ(NanRgb(), (Rgb8{112, 112, 128}));                           // neutral blue-grey
  // viridis: dark purple at 0, yellow at 1; cool-warm: blue, grey, red.
  const Rgb8 v0 = ColormapRgb(Colormap::kViridis, 0.0), v1 = ColormapRgb(Colormap::kViridis, 1.0);
  EXPECT_NEAR(v0[0], 68, 3);
  EXPECT_NEAR(v0[2], 84, 3);
  EXPECT_NEAR(v1[0], 253, 3);
  EXPECT_NEAR(v1[1], 231, 3);
  EXPECT_GT(ColormapRgb(Colormap::kCoolWarm, 0.0)[2], 150);
  EXPECT_EQ(ColormapRgb(Colormap::kCoolWarm, 0.5), (Rgb8{221, 221, 221}));
  EXPECT_GT(ColormapRgb(Colormap::kCoolWarm, 1.0)[0], 150);
  EXPECT_LT(ColormapRgb(Colormap::kInferno, 0.0)[0], 10);
}

TEST(PngIo, WrittenPixelsReadBack) {
  TempDir dir;
  const std::vector<std::uint8_t> rgb = {1, 2, 3, 4, 5, 6, 7, 8, 9, 250, 251, 252};
  ASSERT_TRUE(WritePngRgb(dir.file("p.png"), 2, 2, rgb).ok());
  const Png p = ReadPngForTest(dir.file("p.png"));
  EXPECT_EQ(p.width, 2);
  EXPECT_EQ(p.height, 2);
  EXPECT_EQ(p.rgb, rgb);
}

TEST(PngIo, BadInputWritesNothing) {
  TempDir dir;
  testing::ExpectOneLineNaming(WritePngRgb(dir.file("a.png"), 0, 2, {}), "a.png");
  testing::ExpectOneLineNaming(WritePngRgb(dir.file("c.png"), 2, 2, std::vector<std::uint8_t>(5)), "c.png");
  EXPECT_TRUE(testing::ListDir(dir.path()).empty());
  EXPECT_FALSE(WritePngRgb(dir.file("missing/d.png"), 1, 1, {1, 2, 3}).ok());
}

}  // namespace
}  // namespace umbra
