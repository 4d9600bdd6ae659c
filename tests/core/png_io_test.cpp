// core/png_io.h: colour maps, NaN, the colour bar, and bad input that writes nothing.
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

TEST(PngIo, ColourMapsNanAndColourBar) {
  TempDir dir;
  Image img = Image::Zeros(4, 2);
  img.at(0, 0) = 0.0f;
  img.at(1, 0) = 1.0f;
  img.at(2, 0) = NAN;
  img.at(3, 0) = 5.0f;  // clamped to the top
  ASSERT_TRUE(WritePng(dir.file("g.png"), img, Colormap::kGray, 0.0, 1.0).ok());
  Png g = ReadPngForTest(dir.file("g.png"));
  ASSERT_EQ(g.width, 4);
  ASSERT_EQ(g.height, 2);
  EXPECT_EQ(g.rgb[0], 0);
  EXPECT_EQ(g.rgb[3], 255);
  EXPECT_EQ(g.rgb[9], 255);
  EXPECT_EQ(g.rgb[6], 112);  // NaN: neutral blue-grey
  EXPECT_EQ(g.rgb[8], 128);
  ASSERT_TRUE(WritePng(dir.file("v.png"), img, Colormap::kViridis, 0.0, 1.0, true).ok());
  Png v = ReadPngForTest(dir.file("v.png"));
  EXPECT_GT(v.width, 4);  // colour bar added
  // viridis: dark purple at 0, yellow at 1.
  EXPECT_NEAR(v.rgb[0], 68, 3);
  EXPECT_NEAR(v.rgb[2], 84, 3);
  EXPECT_NEAR(v.rgb[3], 253, 3);
  EXPECT_NEAR(v.rgb[4], 231, 3);
  for (Colormap map : {Colormap::kInferno, Colormap::kCoolWarm})
    EXPECT_TRUE(WritePng(dir.file("m.png"), img, map, -1.0, 1.0).ok());
}

TEST(PngIo, BadInputWritesNothing) {
  TempDir dir;
  Image img = Image::Zeros(3, 3);
  img.pixels.pop_back();
  testing::ExpectOneLineNaming(WritePng(dir.file("a.png"), img, Colormap::kGray, 0, 1), "a.png");
  testing::ExpectOneLineNaming(WritePng(dir.file("b.png"), Image::Zeros(2, 2), Colormap::kGray, 0, NAN),
                               "b.png");
  testing::ExpectOneLineNaming(WritePngRgb(dir.file("c.png"), 2, 2, std::vector<std::uint8_t>(5)), "c.png");
  EXPECT_TRUE(testing::ListDir(dir.path()).empty());
  EXPECT_FALSE(WritePngRgb(dir.file("missing/d.png"), 1, 1, {1, 2, 3}).ok());
}

}  // namespace
}  // namespace umbra
