// core/exr_io.h: round trips keep NaN; the Y channel is read, other layouts rejected.
#include "core/exr_io.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "tests/core/io_test_util.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

TEST(ExrIo, RoundTripKeepsNan) {
  TempDir dir;
  Image img = Image::Zeros(5, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) img.at(x, y) = 0.1f * x + 1.7f * y;
  img.at(2, 1) = NAN;
  ASSERT_TRUE(WriteExr(dir.file("d.exr"), img).ok());
  auto back = ReadExr(dir.file("d.exr"));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->width, 5);
  ASSERT_EQ(back->height, 3);
  for (size_t i = 0; i < img.pixels.size(); ++i) {
    if (std::isnan(img.pixels[i]))
      EXPECT_TRUE(std::isnan(back->pixels[i]));
    else
      EXPECT_EQ(back->pixels[i], img.pixels[i]);
  }
}

void WriteExrChannel(const std::string& path, const char* channel) {
  std::vector<float> v(4, 2.5f);
  Imf::Header header(2, 2);
  header.channels().insert(channel, Imf::Channel(Imf::FLOAT));
  Imf::OutputFile file(path.c_str(), header);
  Imf::FrameBuffer fb;
  fb.insert(channel,
            Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(v.data()), sizeof(float), 2 * sizeof(float)));
  file.setFrameBuffer(fb);
  file.writePixels(2);
}

TEST(ExrIo, ReadsYAndRejectsOthers) {
  TempDir dir;
  WriteExrChannel(dir.file("y.exr"), "Y");
  auto y = ReadExr(dir.file("y.exr"));
  ASSERT_TRUE(y.ok()) << y.status().ToString();
  EXPECT_EQ(y->at(1, 1), 2.5f);
  WriteExrChannel(dir.file("r.exr"), "R");
  testing::ExpectOneLineNaming(ReadExr(dir.file("r.exr")).status(), "r.exr", "'Z' or 'Y'");
  testing::WriteTextFile(dir.file("e.exr"), "");
  testing::ExpectOneLineNaming(ReadExr(dir.file("e.exr")).status(), "e.exr", "empty");
  testing::WriteTextFile(dir.file("t.exr"), "not an exr file at all");
  testing::ExpectOneLineNaming(ReadExr(dir.file("t.exr")).status(), "t.exr", "EXR");
  Image big = Image::Zeros(64, 64);
  ASSERT_TRUE(WriteExr(dir.file("big.exr"), big).ok());
  testing::Truncate(dir.file("big.exr"), dir.file("cut.exr"), 0.5);
  testing::ExpectOneLineNaming(ReadExr(dir.file("cut.exr")).status(), "cut.exr");
  EXPECT_FALSE(WriteExr(dir.file("x.exr"), Image{}).ok());
  EXPECT_FALSE(fs::exists(dir.file("x.exr")));
}

}  // namespace
}  // namespace umbra
