// Writing files so that nothing half-written is ever left behind (DESIGN.md section 5): write to a
// temporary file beside the target, then rename over it. When several ranks run one command together
// (core/communicator.h), only rank 0 of the default communicator writes; the others return Ok at once.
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

// A folder of outputs that appear together or not at all: calls `write(staging_folder)` on a hidden staging
// folder beside `dir` (`.NAME.staging-PID`), then moves every file it wrote into `dir` (created if needed).
// On failure the staging folder and every folder this call created are removed. A `dir` that exists and is
// not a folder is refused.
Status WriteFolderAtomically(const std::string& dir, const std::function<Status(const std::string&)>& write);

}  // namespace umbra
