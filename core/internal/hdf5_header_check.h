// libhdf5 1.10 reads out of bounds or allocates wildly on some damaged object headers (found by
// tests/core/fuzz/run_hdf5_fuzzer.sh), before any check of Umbra's can see them. So before a file is opened
// for reading, a forked child opens it and reads every object's header (each dataset's type, dataspace and
// creation properties, each attribute's); when the child dies, the file is refused with one clear error
// instead of the reader crashing. A read past a buffer that does not fault in the child is not seen (only
// ASan sees those: the fuzzer). Its cost is measured in docs/robustness.md.
#pragma once

#include <string>

#include "core/status.h"

namespace umbra::h5 {

// Ok when the child read every header, or the library refused the file cleanly (the reader then says
// why); a FormatError naming `path` when the child crashed or took more than `seconds`. Ok when no child
// can be forked (the check is then skipped). The same unchanged file (device, inode, size, modification
// time) as the last one found sound is not checked again.
Status CheckHeadersInChild(const std::string& path, int seconds = 30);

// The same with the child's work given (for tests): `work` runs in the child on `path`, its return is the
// child's exit code; no identity is remembered.
Status CheckInChild(const std::string& path, int seconds, int (*work)(const std::string& path));

}  // namespace umbra::h5
