// libFuzzer binary: clang++ -fsanitize=fuzzer (see run_hdf5_fuzzer.sh). A fault in Umbra's code aborts
// (libFuzzer keeps the input); one inside libhdf5 is counted and printed, not a finding.
#include <cstdio>
#include <cstdlib>

#include "tests/core/fuzz/hdf5_fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const umbra::fuzz::ChildReport r = umbra::fuzz::ReadHdf5InChild(data, size);
  if (r.outcome == umbra::fuzz::ChildOutcome::kUmbraFault) {
    std::fprintf(stderr, "Umbra fault: %s\n", r.detail.c_str());
    std::abort();
  }
  if (r.outcome == umbra::fuzz::ChildOutcome::kLibraryFault)
    std::fprintf(stderr, "libhdf5 fault (not counted): %s\n", r.detail.c_str());
  return 0;
}
