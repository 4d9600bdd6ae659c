#include "drivers/registry.h"

#include <fmt/format.h>

#include "drivers/picoquant/picoquant_tagger.h"
#include "drivers/serial/serial_galvo.h"
#include "drivers/sim/sim_galvo.h"
#include "drivers/sim/sim_tagger.h"
#include "drivers/usb/fpga_tagger.h"

namespace umbra::drivers {

const char* DeviceKindName(DeviceKind kind) { return kind == DeviceKind::kGalvo ? "galvo" : "tagger"; }

SimOpticalBench& DeviceContext::Bench() {
  if (!bench) bench = std::make_shared<SimOpticalBench>(GetClock());
  return *bench;
}

std::shared_ptr<Clock> DeviceContext::GetClock() {
  if (!clock) clock = bench ? bench->shared_clock() : MakeSystemClock();
  return clock;
}

const std::vector<Backend>& Backends() {
  static const std::vector<Backend> kBackends = {
      SimGalvoBackend(),  DacGalvoBackend(),   OptotuneGalvoBackend(),
      SimTaggerBackend(), FpgaTaggerBackend(), PicoQuantTaggerBackend(),
  };
  return kBackends;
}

Result<const Backend*> FindBackend(DeviceKind kind, const ConnectionString& c) {
  std::vector<const Backend*> matches;
  std::vector<std::string> schemes;
  for (const Backend& b : Backends()) {
    if (b.kind != kind) continue;
    if (schemes.empty() || schemes.back() != b.scheme) schemes.push_back(b.scheme);
    if (b.scheme == c.scheme) matches.push_back(&b);
  }
  if (matches.empty())
    return InvalidArgumentError(fmt::format("connection '{}': no {} backend '{}' (known: {})", c.text,
                                            DeviceKindName(kind), c.scheme, fmt::join(schemes, ", ")));
  if (matches.size() == 1 && matches[0]->protocol.empty()) return matches[0];
  std::vector<std::string> protocols;
  for (const Backend* b : matches) protocols.push_back(b->protocol);
  auto it = c.params.find("protocol");
  if (it == c.params.end())
    return InvalidArgumentError(
        fmt::format("connection '{}': say which protocol=... ({})", c.text, fmt::join(protocols, ", ")));
  for (const Backend* b : matches)
    if (b->protocol == it->second) return b;
  return InvalidArgumentError(fmt::format("connection '{}': unknown protocol '{}' (known: {})", c.text,
                                          it->second, fmt::join(protocols, ", ")));
}

namespace {
template <typename Device, typename Open>
Result<std::unique_ptr<Device>> OpenDevice(DeviceKind kind, const std::string& text, DeviceContext& ctx,
                                           Open open) {
  UMBRA_ASSIGN_OR_RETURN(ConnectionString c, ParseConnectionString(text));
  UMBRA_ASSIGN_OR_RETURN(const Backend* backend, FindBackend(kind, c));
  UMBRA_ASSIGN_OR_RETURN(Settings settings, ResolveSettings(c.text, backend->capabilities, c.params));
  return open(*backend, c, settings);
}
}  // namespace

Result<DeviceContext> MakeDeviceContext(const std::string& tagger_connection) {
  DeviceContext ctx;
  UMBRA_ASSIGN_OR_RETURN(ConnectionString c, ParseConnectionString(tagger_connection));
  if (c.scheme == "sim") {
    auto it = c.params.find("speed");
    UMBRA_ASSIGN_OR_RETURN(ctx.clock, SimClockForSpeed(c.text, it == c.params.end() ? "max" : it->second));
  } else {
    ctx.clock = MakeSystemClock();
  }
  ctx.Bench();
  return ctx;
}

Result<std::unique_ptr<GalvoScanner>> OpenGalvo(const std::string& text, DeviceContext& ctx) {
  return OpenDevice<GalvoScanner>(DeviceKind::kGalvo, text, ctx,
                                  [&](const Backend& b, const ConnectionString& c, const Settings& s) {
                                    return b.open_galvo(c, s, ctx);
                                  });
}

Result<std::unique_ptr<TimeTagger>> OpenTagger(const std::string& text, DeviceContext& ctx) {
  return OpenDevice<TimeTagger>(DeviceKind::kTagger, text, ctx,
                                [&](const Backend& b, const ConnectionString& c, const Settings& s) {
                                  return b.open_tagger(c, s, ctx);
                                });
}

}  // namespace umbra::drivers
