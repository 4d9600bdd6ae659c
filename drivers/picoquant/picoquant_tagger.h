// PicoQuant MultiHarp / HydraHarp / PicoHarp through the vendor library (mhlib, hhlib, phlib), loaded with
// dlopen at run time: always compiled, never a build dependency. The call sequence is that of PicoQuant's
// public demos: OpenDevice, Initialize (HH/PH: Calibrate), SetSyncDiv, sync and input offsets, StartMeas,
// ReadFiFo, StopMeas, CloseDevice.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "drivers/backend.h"
#include "drivers/time_tagger.h"

namespace umbra::drivers {

enum class PicoQuantFamily { kMultiHarp, kHydraHarp, kPicoHarp };
// "mhlib" | "hhlib" | "phlib".
Result<PicoQuantFamily> PicoQuantFamilyFromName(const std::string& name);
const char* PicoQuantLibraryName(PicoQuantFamily family);

// Where the library is looked for when no explicit path is given (the installers' default locations).
std::vector<std::string> PicoQuantLibraryCandidates(PicoQuantFamily family);
// The first candidate that dlopen accepts, or "" (for `umbra devices`).
std::string FindPicoQuantLibrary(PicoQuantFamily family);

struct PicoQuantOptions {
  PicoQuantFamily family = PicoQuantFamily::kMultiHarp;
  std::string library_path;        // empty: PicoQuantLibraryCandidates
  int device_index = 0;            // 0..7
  int acquisition_ms = 360000000;  // StartMeas tacq (the demos' maximum)
  int sync_wait_ms = 1000;  // Start: how long to wait for the sync rate to show (the meters update slowly)
};

// Opens and initialises the device (T3 until Configure says otherwise). NotFound when the library or the
// device is missing, DeviceError with the library's error string otherwise.
Result<std::unique_ptr<TimeTagger>> OpenPicoQuantTagger(const PicoQuantOptions& options);

// The registry entry of `picoquant:` taggers (drivers/registry.cpp).
Backend PicoQuantTaggerBackend();

}  // namespace umbra::drivers
