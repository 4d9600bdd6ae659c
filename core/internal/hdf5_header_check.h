// libhdf5 1.10 reads out of bounds or allocates wildly on some damaged object headers (found by
// tests/core/fuzz/run_hdf5_fuzzer.sh), before any check of Umbra's can see them. So before a file is opened
// for reading, a forked child opens it and reads every object's header (each dataset's type, dataspace and
// creation properties, each attribute's); when the child dies, the file is refused with one clear error
// instead of the reader crashing. Its cost is measured in docs/robustness.md.
#pragma once

#include <string>

#include "core/status.h"

namespace umbra::h5 {

// Ok when the child read every header, or the library refused the file cleanly (the reader then says
// why); a FormatError naming `path` when the child crashed or took more than `seconds`. Ok when no child
// can be forked (the check is then skipped).
Status CheckHeadersInChild(const std::string& path, int seconds = 30);

}  // namespace umbra::h5
