// Writing files so that nothing half-written is ever left behind (DESIGN.md section 5): write to a
// temporary file beside the target, then rename over it.
#pragma once

#include <functional>
#include <string>

#include "core/status.h"

namespace umbra {

// Calls `write(temporary_path)`; on success fsyncs and renames it to `path`, otherwise removes it.
// The temporary lives in the same folder (rename is atomic there) and is named `.PATH.tmp-PID`. `write` must
// report every write error (close its file and check); a full disk then leaves `path` as it was. A `path`
// that exists and is not a regular file (a device, FIFO, folder) is refused.
Status WriteFileAtomically(const std::string& path, const std::function<Status(const std::string&)>& write);

// The same for a byte buffer.
Status WriteBytesAtomically(const std::string& path, const std::string& bytes);

}  // namespace umbra
