// One registry entry: a backend's connection scheme, its settings described as data and how it opens.
// Each backend exports its entries (e.g. SimGalvoBackend() in drivers/sim/sim_galvo.h); drivers/registry.cpp
// lists them explicitly (no static registration).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "drivers/capability.h"
#include "drivers/clock.h"
#include "drivers/connection_string.h"
#include "drivers/galvo_scanner.h"
#include "drivers/sim/sim_optical_bench.h"
#include "drivers/time_tagger.h"

namespace umbra::drivers {

enum class DeviceKind { kGalvo, kTagger };
const char* DeviceKindName(DeviceKind kind);

// What devices opened together share: the simulated optical bench (sim galvo + sim tagger) and its clock.
// Missing pieces are created on first use: a bench on `clock`, and the system clock.
struct DeviceContext {
  std::shared_ptr<Clock> clock;
  std::shared_ptr<SimOpticalBench> bench;
  SimOpticalBench& Bench();
  std::shared_ptr<Clock> GetClock();
};

struct Backend {
  DeviceKind kind = DeviceKind::kGalvo;
  // Every field has a default (a table names only the ones it sets: a galvo no open_tagger).
  std::string scheme{};    // "sim", "serial", "usb", "picoquant"
  std::string protocol{};  // serial backends: the `protocol=` value that selects them; else ""
  std::string summary{};
  std::string example{};  // a connection string
  std::vector<Capability> capabilities{};
  std::function<Result<std::unique_ptr<GalvoScanner>>(const ConnectionString&, const Settings&,
                                                      DeviceContext&)>
      open_galvo{};
  std::function<Result<std::unique_ptr<TimeTagger>>(const ConnectionString&, const Settings&, DeviceContext&)>
      open_tagger{};
};

}  // namespace umbra::drivers
