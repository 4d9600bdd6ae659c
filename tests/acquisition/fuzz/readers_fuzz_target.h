// The fuzz entry point for the readers whose parsing is Umbra's own besides PTU (issue 18): PLY/OBJ meshes,
// sensor model JSON, scan plan JSON and the MATLAB v5 layout check that runs before libmatio. Shared by the
// libFuzzer binary (readers_fuzzer.cpp, built with clang by run_readers_fuzzer.sh) and the replay test that
// runs it over seeded mutations in every build. HDF5 and libmatio themselves are not fuzzed here: libhdf5
// 1.10 crashes on damaged object headers, which is the library's, not Umbra's, to fix.
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/status.h"

namespace umbra::acquisition::fuzz {

// The first byte picks the reader (mod 5: PLY, OBJ, sensor model, scan plan, .mat layout), the rest is the
// file. Returns the reader's error (ok for a readable file); aborts when an error is not one line naming the
// file or an accepted value breaks its invariants (a mesh that does not validate, a plan that does not).
Status FuzzReaderBytes(const std::uint8_t* data, size_t size);

}  // namespace umbra::acquisition::fuzz
