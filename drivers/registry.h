// The device registry: the explicit list of the entries every backend exports (drivers/backend.h; no static
// registration). OpenGalvo / OpenTagger pick the backend from the connection string (DESIGN.md section 4)
// and check its settings against the backend's capabilities.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "drivers/backend.h"

namespace umbra::drivers {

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
