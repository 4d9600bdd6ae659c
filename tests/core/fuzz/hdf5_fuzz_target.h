// The fuzz entry point for the HDF5 readers (native / tal / Zaragoza captures, volumes), shared by the
// libFuzzer binary (hdf5_fuzzer.cpp, built with clang by run_hdf5_fuzzer.sh) and the replay test that runs
// it over seeded mutations in every build (issue 18). libhdf5 1.10 itself crashes or loops on some damaged
// object headers, which no check before it can see; so each input is read in a forked child, and a crash or
// hang counts against Umbra only when it happens in Umbra's own code.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace umbra::fuzz {

enum class ChildOutcome {
  kRead,          // the work returned (a value, or errors that are one line naming the file)
  kLibraryFault,  // a signal (or the time bound) while libhdf5's own code was executing
  kUmbraFault,    // a crash, hang, abort or bad error message with Umbra's code at fault
};

struct ChildReport {
  ChildOutcome outcome = ChildOutcome::kRead;
  bool refused = false;  // kRead: what the work returned (the readers refused the file)
  std::string detail;    // kUmbraFault / kLibraryFault: what the child reported
};

// Runs `work` in a forked child bounded to `seconds` (and, without ASan, to 1 GiB of address space).
// Whose code a fatal signal or the time bound interrupted decides between the two faults: the interrupted
// instruction and then its callers, passing over the C/C++ runtimes and zlib, until Umbra's (the binary's)
// or libhdf5's; Umbra's when undecided.
ChildReport RunInChild(const std::function<bool()>& work, unsigned seconds);
// Ends the child of RunInChild as an Umbra fault reporting `what`.
[[noreturn]] void EndChildWithUmbraFault(const std::string& what);

// Writes `data` to a temporary file and reads it with ReadCapture and ReadVolume in RunInChild; an error
// not one line naming the file is an Umbra fault. `refused`: both readers refused it.
ChildReport ReadHdf5InChild(const std::uint8_t* data, size_t size, unsigned seconds = 20);

}  // namespace umbra::fuzz
