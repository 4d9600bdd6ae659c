// libFuzzer binary: clang++ -fsanitize=fuzzer (see run_readers_fuzzer.sh).
#include "tests/acquisition/fuzz/readers_fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  (void)umbra::acquisition::fuzz::FuzzReaderBytes(data, size);
  return 0;
}
