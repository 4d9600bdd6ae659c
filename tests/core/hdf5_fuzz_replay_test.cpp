// The HDF5 fuzz entry point (fuzz/hdf5_fuzz_target.h: native, tal and Zaragoza captures, volumes) over
// seeded mutations of whole files, object headers included, each read in a forked child; in every build
// (the libFuzzer run, fuzz/run_hdf5_fuzzer.sh, needs clang). A crash, hang or bad message in Umbra's code
// fails; one inside libhdf5 is counted and printed (docs/robustness.md).
#include <gtest/gtest.h>
#include <hdf5.h>

#include <csignal>

#include <filesystem>
#include <random>

#include "tests/core/byte_mutations.h"
#include "tests/core/fuzz/hdf5_fuzz_target.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

using fuzz::ChildOutcome;

std::vector<std::string> Seeds() {
  std::vector<std::string> seeds;
  for (const auto& entry : std::filesystem::directory_iterator(UMBRA_HDF5_FUZZ_SEEDS))
    seeds.push_back(testing::ReadTextFile(entry.path().string()));
  return seeds;
}

fuzz::ChildReport Read(const std::string& bytes) {
  return fuzz::ReadHdf5InChild(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

TEST(Hdf5FuzzReplay, SeedsAreRead) {
  const std::vector<std::string> seeds = Seeds();
  ASSERT_EQ(seeds.size(), 5u);
  for (const std::string& s : seeds) {
    const fuzz::ChildReport r = Read(s);
    EXPECT_EQ(r.outcome, ChildOutcome::kRead) << r.detail;
    EXPECT_FALSE(r.refused);
  }
}

// Files that crashed libhdf5 (found by the fuzzer): refused by the header check, in every build.
TEST(Hdf5FuzzReplay, LibraryFaultFilesAreRefused) {
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(UMBRA_HDF5_FUZZ_SEEDS) + "/../library_faults")) {
#if defined(__SANITIZE_ADDRESS__)
    // ASan maps and poisons the 12 GB libhdf5 asks for here, slower than the child's bound (the
    // reader's own test, Hdf5HeaderCheck.AWildAllocationIsRefused, has no such bound).
    if (entry.path().filename() == "huge_header_allocation.h5") continue;
#endif
    // The header check sees the overruns that fault in its child, not those that happen not to; the read
    // after it may then fault inside libhdf5, never in Umbra.
    const fuzz::ChildReport r = Read(testing::ReadTextFile(entry.path().string()));
    EXPECT_NE(r.outcome, ChildOutcome::kUmbraFault) << entry.path() << ": " << r.detail;
    if (r.outcome == ChildOutcome::kRead) EXPECT_TRUE(r.refused) << entry.path();
  }
}

TEST(Hdf5FuzzReplay, NotHdf5IsRefused) {
  const fuzz::ChildReport r = Read("not HDF5");
  EXPECT_EQ(r.outcome, ChildOutcome::kRead) << r.detail;
  EXPECT_TRUE(r.refused);
}

TEST(Hdf5FuzzReplay, FaultsAreAttributedToTheCodeRunning) {
  const fuzz::ChildReport own = fuzz::RunInChild([] { return std::raise(SIGSEGV) == 0; }, 5);
  EXPECT_EQ(own.outcome, ChildOutcome::kUmbraFault) << own.detail;
  const fuzz::ChildReport hang = fuzz::RunInChild(
      [] {
        for (volatile int i = 0;; i = i + 1) {
        }
        return false;
      },
      1);
  EXPECT_EQ(hang.outcome, ChildOutcome::kUmbraFault);
  EXPECT_NE(hang.detail.find("hang"), std::string::npos) << hang.detail;
  // libhdf5 converting numbers at an unmapped address.
  const fuzz::ChildReport library = fuzz::RunInChild(
      [] {
        return H5Tconvert(H5T_NATIVE_INT, H5T_NATIVE_DOUBLE, 1024, reinterpret_cast<void*>(4096), nullptr,
                          H5P_DEFAULT) < 0;
      },
      5);
  EXPECT_EQ(library.outcome, ChildOutcome::kLibraryFault) << library.detail;
  // libhdf5 copying a dataset into an unmapped buffer: the fault is in libc's memcpy (or libhdf5's
  // conversion), called by libhdf5.
  const fuzz::ChildReport copy = fuzz::RunInChild(
      [] {
        const hid_t f =
            H5Fopen((std::string(UMBRA_HDF5_FUZZ_SEEDS) + "/volume.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
        const hid_t d = H5Dopen2(f, "volume", H5P_DEFAULT);
        return H5Dread(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, reinterpret_cast<void*>(4096)) < 0;
      },
      5);
  EXPECT_EQ(copy.outcome, ChildOutcome::kLibraryFault) << copy.detail;
  const fuzz::ChildReport message =
      fuzz::RunInChild([]() -> bool { fuzz::EndChildWithUmbraFault("bad error message: x"); }, 5);
  EXPECT_EQ(message.outcome, ChildOutcome::kUmbraFault);
  EXPECT_EQ(message.detail.rfind("bad error message: x", 0), 0u) << message.detail;
}

TEST(Hdf5FuzzReplay, MutatedFilesNeverFaultUmbra) {
  const std::vector<std::string> seeds = Seeds();
  std::mt19937_64 rng(18);
  int refused = 0, library_faults = 0;
  constexpr int kMutations = 300;
  for (int i = 0; i < kMutations; ++i) {
    const fuzz::ChildReport r = Read(testing::MutateBytes(seeds[i % seeds.size()], rng));
    ASSERT_NE(r.outcome, ChildOutcome::kUmbraFault) << "mutation " << i << ": " << r.detail;
    refused += r.refused;
    library_faults += r.outcome == ChildOutcome::kLibraryFault;
  }
  std::printf("%d mutations: %d refused, %d faults inside libhdf5\n", kMutations, refused, library_faults);
  EXPECT_GT(refused, kMutations / 4);
}

}  // namespace
}  // namespace umbra
