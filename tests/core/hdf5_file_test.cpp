// core/hdf5_file.h: errors name the file and the dataset, without HDF5's own diagnostics.
#include "core/internal/hdf5_file.h"

#include <gtest/gtest.h>

#include "tests/core/io_test_util.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

using testing::TempDir;

TEST(Hdf5File, ErrorsNameFileAndDatasetWithoutHdf5Noise) {
  TempDir dir;
  {
    auto f = h5::File::Create(dir.file("a.h5"));
    ASSERT_TRUE(f->WriteScalar("g/x", 2.0).ok());
    ASSERT_TRUE(f->WriteBool("flag", true).ok());
    ASSERT_TRUE(f->WriteEnum("e", {{"A", 1}, {"B", 7}}, 7).ok());
  }
  auto f = h5::File::OpenReadOnly(dir.file("a.h5"));
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(*f->ReadScalar("g/x"), 2.0);
  EXPECT_EQ(*f->ReadScalar("flag"), 1.0);
  EXPECT_EQ(*f->ReadScalar("e"), 7.0);
  EXPECT_TRUE(f->IsGroup("g"));
  testing::ExpectOneLineNaming(f->ReadScalar("g").status(), "a.h5", "'g'");
  testing::ExpectOneLineNaming(f->ReadScalar("g/y").status(), "a.h5", "'g/y'");
  testing::ExpectOneLineNaming(f->ReadString("g/x").status(), "a.h5", "expected a string");
  // HDF5's own error stack stays silent: nothing reaches stderr.
  ::testing::internal::CaptureStderr();
  auto missing = h5::File::OpenReadOnly(dir.file("a.h5"))->Read<double>("nope/deeper");
  testing::WriteTextFile(dir.file("junk.h5"), "\x89HDF\r\n\x1a\n garbage garbage garbage");
  auto junk = h5::File::OpenReadOnly(dir.file("junk.h5"));
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_FALSE(missing.ok());
  testing::ExpectOneLineNaming(junk.status(), "junk.h5");
}

}  // namespace
}  // namespace umbra
