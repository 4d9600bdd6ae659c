// libhdf5 1.10 reads out of bounds or allocates wildly on some damaged object headers (found by
// tests/core/fuzz/run_hdf5_fuzzer.sh), before any check of Umbra's can see them. So before a file is opened
// for reading, a child process opens it and reads every object's header (core/internal/hdf5_header_read.h);
// when the child dies, the file is refused with one clear error instead of the reader crashing. The child is
// whichever starts faster: a fork of this process while it holds little memory in small pages (a few ms),
// the checker executable `umbra-hdf5-check` (core/hdf5_header_checker.cpp) started with posix_spawn once it
// holds more (a fork copies the page tables, ~0.2 s per GiB in 4 KiB pages, little for transparent huge pages
// such as numpy's large arrays; a spawn copies none and costs what loading libhdf5 costs, ~15-50 ms). Both do
// the same work (core/internal/hdf5_header_read.h). A read past a buffer that does not fault in the child is
// not seen (only ASan sees those: the fuzzer). Its cost is measured in docs/robustness.md.
#pragma once

#include <cstddef>
#include <string>

#include "core/status.h"

namespace umbra::h5 {

// Ok when the child read every header, or the library refused the file cleanly (the reader then says
// why); a FormatError naming `path` when the child crashed or took more than `seconds`. Ok when no child
// can be started (the check is then skipped). The same unchanged file (device, inode, size, modification
// time) as the last one found sound is not checked again.
Status CheckHeadersInChild(const std::string& path, int seconds = 30);

// The checker executable: the one this library was built with (its build tree), else the installed one
// (libexec/umbra/umbra-hdf5-check); "" when neither is there (CheckHeadersInChild then always forks).
std::string CheckerPath();

// How CheckHeadersInChild starts its child in a process with `small_page_bytes` resident in small pages:
// spawned above kSpawnAboveSmallPageBytes (where the spawn is the cheaper, docs/robustness.md) when the
// checker is there, else forked.
enum class ChildStart { kForked, kSpawned };
inline constexpr std::size_t kSpawnAboveSmallPageBytes = std::size_t{256} << 20;
ChildStart ChildStartFor(std::size_t small_page_bytes);
// This process's resident memory less its transparent huge pages (/proc/self/smaps_rollup): what a fork
// copies page tables for; 0 when unknown.
std::size_t SmallPageResidentBytes();

// The same check with the child given (for tests; no identity is remembered): `checker` is run as
// `checker path`, or `work` runs in a forked child on `path` and its return is the child's exit code.
Status CheckInSpawnedChild(const std::string& checker, const std::string& path, int seconds);
Status CheckInChild(const std::string& path, int seconds, int (*work)(const std::string& path));

}  // namespace umbra::h5
