// libFuzzer binary: clang++ -fsanitize=fuzzer (see run_ptu_fuzzer.sh).
#include "tests/acquisition/fuzz/ptu_fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  (void)umbra::acquisition::fuzz::FuzzPtuBytes(data, size);
  return 0;
}
