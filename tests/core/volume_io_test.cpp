// core/volume_io.h: volume.h5 round trip, layout and bad input.
#include "core/volume_io.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/internal/hdf5_file.h"
#include "tests/core/io_test_util.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

TEST(VolumeIo, RoundTripAndLayout) {
  TempDir dir;
  Volume v = Volume::Zeros({-0.5, 0.5, -0.25, 0.25, 0.1, 1.1}, 4, 3, 5);
  for (size_t i = 0; i < v.values.size(); ++i) v.values[i] = 0.01f * i;
  ASSERT_TRUE(WriteVolume(v, dir.file("volume.h5")).ok());
  auto back = ReadVolume(dir.file("volume.h5"));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->values, v.values);
  EXPECT_EQ(back->x, v.x);
  EXPECT_EQ(back->z, v.z);
  EXPECT_TRUE(IsVolumeFile(dir.file("volume.h5")));
  // (X, Y, Z) on disk with z fastest.
  auto f = h5::File::OpenReadOnly(dir.file("volume.h5"));
  std::vector<hsize_t> shape;
  auto raw = f->Read<float>("volume", &shape);
  ASSERT_TRUE(raw.ok());
  EXPECT_EQ(shape, (std::vector<hsize_t>{4, 3, 5}));
  EXPECT_EQ((*raw)[(2 * 3 + 1) * 5 + 4], v.at(2, 1, 4));
}

TEST(VolumeIo, BadInput) {
  TempDir dir;
  Volume v = Volume::Zeros({-0.5, 0.5, -0.25, 0.25, 0.1, 1.1}, 4, 3, 5);
  ASSERT_TRUE(WriteVolume(v, dir.file("good.h5")).ok());
  {
    auto f = h5::File::Create(dir.file("rank.h5"));
    ASSERT_TRUE(f->Write("volume", {4, 15}, v.values).ok());
  }
  testing::ExpectOneLineNaming(ReadVolume(dir.file("rank.h5")).status(), "rank.h5", "rank 3");
  {
    auto f = h5::File::Create(dir.file("str.h5"));
    ASSERT_TRUE(f->WriteString("volume", "no").ok());
  }
  testing::ExpectOneLineNaming(ReadVolume(dir.file("str.h5")).status(), "str.h5", "'volume'");
  {
    auto f = h5::File::Create(dir.file("nox.h5"));
    ASSERT_TRUE(f->Write("volume", {4, 3, 5}, v.values).ok());
    ASSERT_TRUE(f->Write("x", {3}, std::vector<double>{1, 2, 3}).ok());
  }
  testing::ExpectOneLineNaming(ReadVolume(dir.file("nox.h5")).status(), "nox.h5", "'x'");
  testing::ExpectOneLineNaming(ReadVolume(dir.file("missing.h5")).status(), "missing.h5", "not found");
  testing::WriteTextFile(dir.file("empty.h5"), "");
  testing::ExpectOneLineNaming(ReadVolume(dir.file("empty.h5")).status(), "empty.h5", "empty");
  testing::Truncate(dir.file("good.h5"), dir.file("cut.h5"), 0.5);
  testing::ExpectOneLineNaming(ReadVolume(dir.file("cut.h5")).status(), "cut.h5");
  Volume bad = v;
  bad.values.pop_back();
  EXPECT_FALSE(WriteVolume(bad, dir.file("out.h5")).ok());
  EXPECT_FALSE(fs::exists(dir.file("out.h5")));
}

}  // namespace
}  // namespace umbra
