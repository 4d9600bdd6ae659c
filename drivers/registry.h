// The device registry: an explicit list of every backend (no static registration), each with its
// connection scheme and its settings described as data. OpenGalvo / OpenTagger pick the backend from the
// connection string (DESIGN.md section 4) and check its settings against the backend's capabilities.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "drivers/capability.h"
#include "drivers/clock.h"
#include "drivers/connection_string.h"
#include "drivers/galvo_scanner.h"
#include "drivers/sim_bench.h"
#include "drivers/time_tagger.h"

namespace umbra::drivers {

enum class DeviceKind { kGalvo, kTagger };
const char* DeviceKindName(DeviceKind kind);

// What devices opened together share: the simulated bench (sim galvo + sim tagger) and its clock.
// Missing pieces are created on first use: a bench on `clock`, and the system clock.
struct DeviceContext {
  std::shared_ptr<Clock> clock;
  std::shared_ptr<SimBench> bench;
  SimBench& Bench();
  std::shared_ptr<Clock> GetClock();
};

struct Backend {
  DeviceKind kind = DeviceKind::kGalvo;
  std::string scheme;    // "sim", "serial", "usb", "picoquant"
  std::string protocol;  // serial backends: the `protocol=` value that selects them; else ""
  std::string summary;
  std::string example;  // a connection string
  std::vector<Capability> capabilities;
  std::function<Result<std::unique_ptr<GalvoScanner>>(const ConnectionString&, const Settings&,
                                                      DeviceContext&)>
      open_galvo;
  std::function<Result<std::unique_ptr<TimeTagger>>(const ConnectionString&, const Settings&, DeviceContext&)>
      open_tagger;
};

// Every backend this build has, galvos first.
const std::vector<Backend>& Backends();

// The backend a connection string selects (after parsing), or an InvalidArgument naming the choices.
Result<const Backend*> FindBackend(DeviceKind kind, const ConnectionString& connection);

// The context for a scanner and a tagger opened together: a sim tagger's speed decides the clock (speed=max:
// a manual clock; FACTOR: real time scaled; hardware: the system clock). Open the tagger and the galvo with
// it.
Result<DeviceContext> MakeDeviceContext(const std::string& tagger_connection);

Result<std::unique_ptr<GalvoScanner>> OpenGalvo(const std::string& connection, DeviceContext& context);
Result<std::unique_ptr<TimeTagger>> OpenTagger(const std::string& connection, DeviceContext& context);

}  // namespace umbra::drivers
