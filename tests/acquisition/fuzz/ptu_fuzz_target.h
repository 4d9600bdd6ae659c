// The fuzz entry point for the PTU/PHU readers and the TTTR record decoder, shared by the libFuzzer
// binary (ptu_fuzzer.cpp, built with clang by run_ptu_fuzzer.sh or -DUMBRA_FUZZ=ON) and the replay test
// that runs it over mutated real recordings in every build.
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/status.h"

namespace umbra::acquisition::fuzz {

// Parses `data` as a PTU (and as a PHU), decodes and histograms its records, and decodes the bytes as
// raw records of every layout checking that valid records encode back to themselves. Returns the first
// parse error (ok for a readable file); aborts on a broken invariant.
Status FuzzPtuBytes(const std::uint8_t* data, size_t size);

}  // namespace umbra::acquisition::fuzz
