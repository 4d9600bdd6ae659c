#include "drivers/registry.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>

#include "drivers/fpga_tagger.h"
#include "drivers/picoquant_tagger.h"
#include "drivers/serial_galvo.h"
#include "drivers/sim_galvo.h"
#include "drivers/sim_tagger.h"
#include "drivers/usb_transport.h"

namespace umbra::drivers {

namespace {

Capability Int(const char* key, const char* unit, double min, double max, const char* def, const char* what) {
  return {key, SettingType::kInt, unit, min, max, def, {}, what};
}
Capability Real(const char* key, const char* unit, double min, double max, const char* def,
                const char* what) {
  return {key, SettingType::kDouble, unit, min, max, def, {}, what};
}

std::vector<Capability> SerialCommon(const char* protocol) {
  return {
      {"protocol",
       SettingType::kChoice,
       "",
       0,
       -1,
       "",
       {protocol},
       "controller protocol (selects the backend)"},
      Int("baud", "Bd", 300, 4000000, "115200", "baud rate (8N1, no flow control)"),
      Int("timeout_ms", "ms", 1, 60000, "200", "reply timeout per request"),
      Int("settle_timeout_ms", "ms", 1, 60000, "1000", "give up waiting for the mirror to settle after this"),
      Real("limit_deg", "deg", 0, 90, "0",
           "narrow the controller's limits to +-this optical angle (0: keep)"),
  };
}

SerialGalvoOptions SerialOptions(const ConnectionString& c, const Settings& s, DeviceContext& ctx) {
  SerialGalvoOptions o;
  o.path = c.target;
  o.baud = s.integer("baud");
  o.timeout_ms = s.integer("timeout_ms");
  o.settle_timeout_ms = s.integer("settle_timeout_ms");
  o.limit_deg = s.number("limit_deg");
  o.clock = ctx.GetClock();
  return o;
}

// speed=max -> 0; speed=FACTOR -> FACTOR > 0.
Result<double> SimSpeed(const std::string& connection, const std::string& text) {
  if (text == "max") return 0.0;
  char* end = nullptr;
  const double f = std::strtod(text.c_str(), &end);
  // Slower than 1/1000 of real time a scan of a few points would take hours.
  if (text.empty() || *end != '\0' || !(f >= 1e-3) || !std::isfinite(f))
    return InvalidArgumentError(fmt::format(
        "{}: setting 'speed': expected max or a positive real-time factor of at least 0.001, got '{}'",
        connection, text));
  return f;
}

std::shared_ptr<Clock> ClockForSpeed(double speed) {
  if (speed == 0.0) return std::make_shared<ManualClock>();
  if (speed == 1.0) return MakeSystemClock();
  return std::make_shared<ScaledClock>(speed);
}

std::vector<Backend> MakeBackends() {
  std::vector<Backend> b;

  Backend sim_galvo;
  sim_galvo.kind = DeviceKind::kGalvo;
  sim_galvo.scheme = "sim";
  sim_galvo.summary = "simulated galvo: critically damped step response, a marker per point";
  sim_galvo.example = "sim,settle_ms=1";
  sim_galvo.capabilities = {
      Real("settle_ms", "ms", 0, 1000, "1", "time to settle within 1e-3 of a step"),
      Real("limit_deg", "deg", 0.1, 90, "20", "+- optical limit on both axes"),
      {"role",
       SettingType::kChoice,
       "",
       0,
       -1,
       "laser",
       {"laser", "detect"},
       "what the mirror steers: the laser, or the SPAD's view (non-confocal detection)"}};
  sim_galvo.open_galvo = [](const ConnectionString&, const Settings& s,
                            DeviceContext& ctx) -> Result<std::unique_ptr<GalvoScanner>> {
    SimGalvoOptions o;
    o.settle_ms = s.number("settle_ms");
    o.limit_deg = s.number("limit_deg");
    o.role = s.text("role") == "detect" ? SimGalvoRole::kDetect : SimGalvoRole::kLaser;
    UMBRA_RETURN_IF_ERROR(o.Validate());
    ctx.Bench();
    return std::unique_ptr<GalvoScanner>(std::make_unique<SimGalvo>(o, ctx.bench));
  };
  b.push_back(sim_galvo);

  Backend udac;
  udac.kind = DeviceKind::kGalvo;
  udac.scheme = "serial";
  udac.protocol = "udac";
  udac.summary = "microcontroller DAC board speaking UDAC/1 (docs/devices.md)";
  udac.example = "serial:/dev/ttyACM0?protocol=udac&baud=115200";
  udac.capabilities = SerialCommon("udac");
  udac.capabilities.push_back(
      {"checksum", SettingType::kBool, "", 0, -1, "false", {}, "send and require *HH checksums"});
  udac.open_galvo = [](const ConnectionString& c, const Settings& s, DeviceContext& ctx) {
    SerialGalvoOptions o = SerialOptions(c, s, ctx);
    o.checksum = s.flag("checksum");
    return OpenDacGalvo(o);
  };
  b.push_back(udac);

  Backend opto;
  opto.kind = DeviceKind::kGalvo;
  opto.scheme = "serial";
  opto.protocol = "optotune";
  opto.summary = "Optotune MR-E-2 mirror controller, simple (text) or binary framed mode";
  opto.example = "serial:/dev/ttyACM0?protocol=optotune&mode=binary";
  opto.capabilities = SerialCommon("optotune");
  opto.capabilities.push_back(
      {"mode", SettingType::kChoice, "", 0, -1, "simple", {"simple", "binary"}, "protocol mode"});
  opto.capabilities.push_back(
      Real("full_scale_deg", "deg", 0.1, 90, "25", "optical angle at normalised input 1"));
  opto.open_galvo = [](const ConnectionString& c, const Settings& s, DeviceContext& ctx) {
    SerialGalvoOptions o = SerialOptions(c, s, ctx);
    o.full_scale_deg = s.number("full_scale_deg");
    return OpenOptotuneGalvo(o, s.text("mode") == "binary" ? OptotuneMode::kBinary : OptotuneMode::kSimple);
  };
  b.push_back(opto);

  Backend sim_tagger;
  sim_tagger.kind = DeviceKind::kTagger;
  sim_tagger.scheme = "sim";
  sim_tagger.summary =
      "simulated time tagger: generic T3/T2 records rendered from a hidden scene and the sensor model";
  sim_tagger.example = "sim:scene=builtin:T,seed=1,speed=max";
  sim_tagger.capabilities = {
      {"scene",
       SettingType::kString,
       "",
       0,
       -1,
       "builtin:T",
       {},
       "PATH.ply / PATH.obj in wall coordinates, or builtin:NAME"},
      Real("depth_m", "m", 0.01, 100, "0.5", "built-in scenes: distance from the wall"),
      Real("size_m", "m", 0.01, 100, "0.5", "built-in scenes: extent"),
      Int("seed", "", 0, 4294967295.0, "0", "random seed: the same seed gives the same records"),
      {"speed",
       SettingType::kString,
       "",
       0,
       -1,
       "max",
       {},
       "max (manual clock, as fast as possible) or a real-time factor"},
      {"sensor",
       SettingType::kString,
       "",
       0,
       -1,
       "",
       {},
       "sensor model JSON (default: the SensorModel defaults)"},
      Real("signal_per_pulse", "photons", 0, 1, "0.02",
           "expected signal photons per pulse at the wall centre"),
      Real("resolution_ps", "ps", 0.1, 1000, "4", "base resolution (T2 tag unit, T3 bin at binning 0)"),
  };
  sim_tagger.open_tagger = [](const ConnectionString& c, const Settings& s,
                              DeviceContext& ctx) -> Result<std::unique_ptr<TimeTagger>> {
    UMBRA_ASSIGN_OR_RETURN(double speed, SimSpeed(c.text, s.text("speed")));
    if (!ctx.clock && !ctx.bench) ctx.clock = ClockForSpeed(speed);
    SimTaggerOptions o;
    o.scene = s.text("scene");
    o.scene_depth_m = s.number("depth_m");
    o.scene_size_m = s.number("size_m");
    o.seed = std::uint64_t(std::stoull(s.text("seed")));
    o.sensor_path = s.text("sensor");
    o.signal_per_pulse = s.number("signal_per_pulse");
    o.resolution_ps = s.number("resolution_ps");
    ctx.Bench();
    return OpenSimTagger(o, ctx.bench);
  };
  b.push_back(sim_tagger);

  Backend fpga;
  fpga.kind = DeviceKind::kTagger;
  fpga.scheme = "usb";
  fpga.summary = "USB FPGA time tagger speaking UTT/1, generic T2/T3 records on bulk endpoint 0x82";
  fpga.example = "usb:0x1209:0x0001";
  fpga.capabilities = {Int("interface", "", 0, 15, "0", "USB interface to claim"),
                       Int("timeout_ms", "ms", 1, 60000, "500", "command reply timeout"),
                       Int("read_timeout_ms", "ms", 1, 10000, "20", "one bulk read of the record endpoint")};
  fpga.open_tagger = [](const ConnectionString& c, const Settings& s,
                        DeviceContext&) -> Result<std::unique_ptr<TimeTagger>> {
    UMBRA_ASSIGN_OR_RETURN(UsbAddress address, ParseUsbAddress(c.target));
    UMBRA_ASSIGN_OR_RETURN(std::unique_ptr<UsbTransport> t,
                           OpenLibusbTransport(address, s.integer("interface")));
    FpgaTaggerOptions o;
    o.command_timeout_ms = s.integer("timeout_ms");
    o.read_timeout_ms = s.integer("read_timeout_ms");
    return OpenFpgaTagger(std::move(t), o);
  };
  b.push_back(fpga);

  Backend pq;
  pq.kind = DeviceKind::kTagger;
  pq.scheme = "picoquant";
  pq.summary =
      "PicoQuant MultiHarp / HydraHarp / PicoHarp through mhlib / hhlib / phlib (loaded at run time)";
  pq.example = "picoquant:mhlib?device=0";
  pq.capabilities = {Int("device", "", 0, 7, "0", "device index of the vendor library"),
                     {"lib",
                      SettingType::kString,
                      "",
                      0,
                      -1,
                      "",
                      {},
                      "path of the vendor library (default: installer locations)"}};
  pq.open_tagger = [](const ConnectionString& c, const Settings& s,
                      DeviceContext&) -> Result<std::unique_ptr<TimeTagger>> {
    UMBRA_ASSIGN_OR_RETURN(PicoQuantFamily family, PicoQuantFamilyFromName(c.target));
    PicoQuantOptions o;
    o.family = family;
    o.device_index = s.integer("device");
    o.library_path = s.text("lib");
    return OpenPicoQuantTagger(o);
  };
  b.push_back(pq);

  return b;
}

}  // namespace

const char* DeviceKindName(DeviceKind kind) { return kind == DeviceKind::kGalvo ? "galvo" : "tagger"; }

SimBench& DeviceContext::Bench() {
  if (!bench) bench = std::make_shared<SimBench>(GetClock());
  return *bench;
}

std::shared_ptr<Clock> DeviceContext::GetClock() {
  if (!clock) clock = bench ? bench->shared_clock() : MakeSystemClock();
  return clock;
}

const std::vector<Backend>& Backends() {
  static const std::vector<Backend> kBackends = MakeBackends();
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
    UMBRA_ASSIGN_OR_RETURN(double speed, SimSpeed(c.text, it == c.params.end() ? "max" : it->second));
    ctx.clock = ClockForSpeed(speed);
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
