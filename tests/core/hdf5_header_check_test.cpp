// The header check in a child process before every HDF5 read (core/internal/hdf5_header_check.h) on files the
// HDF5 fuzzer found to crash libhdf5 1.10 (tests/core/fuzz/library_faults/): one clear error naming the file,
// not a crash of the reader; good files pass.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>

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

TEST(Hdf5HeaderCheck, AChildCrashOrFailureBecomesOneError) {
  const std::string good = std::string(UMBRA_HDF5_FUZZ_SEEDS) + "/volume.h5";
  // (Under ASan the sanitizer catches the signal and exits 1: "failed ..., exit code 1".)
  testing::ExpectOneLineNaming(
      h5::CheckInChild(good, 5, [](const std::string&) { return std::raise(SIGSEGV); }), "volume.h5",
      "damaged HDF5 file (the HDF5 library");
#if !defined(__SANITIZE_ADDRESS__)
  EXPECT_NE(h5::CheckInChild(good, 5, [](const std::string&) { return std::raise(SIGSEGV); })
                .message()
                .find("crashed reading its object headers: Segmentation fault"),
            std::string::npos);
#endif
  testing::ExpectOneLineNaming(h5::CheckInChild(good, 5, [](const std::string&) { return 3; }), "volume.h5",
                               "exit code 3");
  EXPECT_TRUE(h5::CheckInChild(good, 5, [](const std::string&) { return 0; }).ok());
}

TEST(Hdf5HeaderCheck, ALargeProcessSpawnsTheCheckerExecutable) {
  // The build tree's umbra-hdf5-check is found: a process holding much memory spawns it, a small one forks.
  const std::string checker = h5::CheckerPath();
  ASSERT_FALSE(checker.empty());
  EXPECT_EQ(h5::ChildStartFor(std::size_t{1} << 30), h5::ChildStart::kSpawned);
  EXPECT_EQ(h5::ChildStartFor(std::size_t{16} << 20), h5::ChildStart::kForked);
  EXPECT_GT(h5::SmallPageResidentBytes(), 0u);  // this process, from /proc/self/smaps_rollup
  const std::string good = std::string(UMBRA_HDF5_FUZZ_SEEDS) + "/volume.h5";
  EXPECT_TRUE(h5::CheckInSpawnedChild(checker, good, 30).ok());
  // A checker that dies of a signal, fails or hangs: one error naming the file.
  testing::TempDir dir;
  auto script = [&](const std::string& name, const std::string& body) {
    const std::string path = dir.file(name);
    testing::WriteTextFile(path, "#!/bin/sh\n" + body + "\n");
    std::filesystem::permissions(path, std::filesystem::perms::owner_all);
    return path;
  };
  testing::ExpectOneLineNaming(h5::CheckInSpawnedChild(script("crash", "kill -SEGV $$"), good, 5),
                               "volume.h5", "crashed reading its object headers: Segmentation fault");
  testing::ExpectOneLineNaming(h5::CheckInSpawnedChild(script("fail", "exit 3"), good, 5), "volume.h5",
                               "exit code 3");
  testing::ExpectOneLineNaming(h5::CheckInSpawnedChild(script("hang", "exec sleep 10"), good, 1), "volume.h5",
                               "did not finish");
}

TEST(Hdf5HeaderCheck, AFileThatCrashedTheLibraryIsRefused) {
  // libhdf5 strdup()s a string of a damaged dataset header past its buffer: a SIGSEGV in `umbra info`
  // before the check; whether the overrun faults depends on the heap, refused either way.
  for (const auto& read : {+[](const std::string& p) { return ReadCapture(p).status(); },
                           +[](const std::string& p) { return ReadVolume(p).status(); }})
    testing::ExpectOneLineNaming(read(kFaults + "strdup_overrun.h5"), "strdup_overrun.h5");
}

TEST(Hdf5HeaderCheck, AFileChangedSinceItWasFoundSoundIsCheckedAgain) {
  testing::TempDir dir;
  const std::string path = dir.file("c.h5");
  testing::WriteTextFile(path,
                         testing::ReadTextFile(std::string(UMBRA_HDF5_FUZZ_SEEDS) + "/native_grids.h5"));
  ASSERT_TRUE(h5::CheckHeadersInChild(path).ok());
  ASSERT_TRUE(h5::CheckHeadersInChild(path).ok());  // unchanged: not forked again
  // Another file on the same path (a FIFO: its child blocks for good) is checked again.
  std::filesystem::remove(path);
  ASSERT_EQ(mkfifo(path.c_str(), 0600), 0);
  testing::ExpectOneLineNaming(h5::CheckHeadersInChild(path, 1), "c.h5", "did not finish");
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
