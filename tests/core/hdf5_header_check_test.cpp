// The forked header check before every HDF5 read (core/internal/hdf5_header_check.h) on files the HDF5
// fuzzer found to crash libhdf5 1.10 (tests/core/fuzz/library_faults/): one clear error naming the file,
// not a crash of the reader; good files pass.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include "core/capture_io.h"
#include "core/internal/hdf5_header_check.h"
#include "core/volume_io.h"
#include "tests/core/io_test_util.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

const std::string kFaults = std::string(UMBRA_HDF5_FUZZ_SEEDS) + "/../library_faults/";

TEST(Hdf5HeaderCheck, GoodFilesPass) {
  for (const char* name : {"native_confocal.h5", "zaragoza.hdf5", "volume.h5"})
    EXPECT_TRUE(h5::CheckHeadersInChild(std::string(UMBRA_HDF5_FUZZ_SEEDS) + "/" + name).ok()) << name;
  EXPECT_TRUE(ReadCapture(std::string(UMBRA_HDF5_FUZZ_SEEDS) + "/native_confocal.h5").ok());
}

TEST(Hdf5HeaderCheck, ALibraryCrashBecomesOneError) {
  // libhdf5 strdup()s a string of a damaged dataset header past its buffer (SIGSEGV in `umbra info`).
  const Status s = h5::CheckHeadersInChild(kFaults + "strdup_overrun.h5");
  testing::ExpectOneLineNaming(s, "strdup_overrun.h5", "damaged HDF5 file (the HDF5 library crashed");
  testing::ExpectOneLineNaming(ReadCapture(kFaults + "strdup_overrun.h5").status(), "strdup_overrun.h5",
                               "damaged HDF5 file");
  testing::ExpectOneLineNaming(ReadVolume(kFaults + "strdup_overrun.h5").status(), "strdup_overrun.h5",
                               "damaged HDF5 file");
}

TEST(Hdf5HeaderCheck, AWildAllocationIsRefused) {
  // libhdf5 asks for 12 GB for a damaged object header; it fails and the open is refused.
  testing::ExpectOneLineNaming(ReadCapture(kFaults + "huge_header_allocation.h5").status(),
                               "huge_header_allocation.h5", "HDF5");
}

TEST(Hdf5HeaderCheck, AHangIsBounded) {
  // Opening a FIFO with no writer blocks the child for good (readers refuse FIFOs before the check).
  testing::TempDir dir;
  const std::string fifo = dir.file("pipe.h5");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  testing::ExpectOneLineNaming(h5::CheckHeadersInChild(fifo, 1), "pipe.h5", "did not finish");
}

}  // namespace
}  // namespace umbra
