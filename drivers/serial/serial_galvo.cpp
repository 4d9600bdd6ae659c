#include "drivers/serial/serial_galvo.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "drivers/serial/dac_protocol.h"
#include "drivers/serial/line_framer.h"
#include "drivers/serial/optotune_protocol.h"
#include "drivers/serial/read_until_deadline.h"
#include "drivers/serial/serial_link.h"

namespace umbra::drivers {

namespace {

std::string Printable(std::string_view bytes) {
  std::string out;
  for (char c : bytes) {
    if (c >= 32 && c < 127)
      out.push_back(c);
    else
      out += fmt::format("\\x{:02x}", uint8_t(c));
  }
  return out;
}

GalvoLimits Narrow(GalvoLimits l, double limit_deg) {
  if (limit_deg <= 0) return l;
  l.x_min_deg = std::max(l.x_min_deg, -limit_deg), l.x_max_deg = std::min(l.x_max_deg, limit_deg);
  l.y_min_deg = std::max(l.y_min_deg, -limit_deg), l.y_max_deg = std::min(l.y_max_deg, limit_deg);
  return l;
}

// Waits on the injected clock until `settled()` says so.
template <typename Poll>
Status PollSettled(const SerialGalvoOptions& o, Clock& clock, const std::string& device, Poll settled) {
  const double start = clock.NowSeconds();
  while (true) {
    UMBRA_ASSIGN_OR_RETURN(bool done, settled());
    if (done) return Status::Ok();
    if (clock.NowSeconds() - start > o.settle_timeout_ms * 1e-3)
      return TimeoutError(fmt::format("{}: mirror did not settle within {} ms", device, o.settle_timeout_ms));
    clock.SleepFor(o.settle_poll_ms * 1e-3);
  }
}

// One text line from `link` within o.timeout_ms of `clock` time; `device` and `shown` (the request) name
// the failure: a line over 128 bytes (garbage), a partial line (incomplete) or nothing (no reply).
Result<std::string> ReadLineReply(SerialLink& link, Clock& clock, const SerialGalvoOptions& o,
                                  const std::string& device, const std::string& shown) {
  LineFramer framer(128);
  return ReadUntilDeadline(
      clock, o.timeout_ms,
      {[&](int timeout_ms) { return link.ReadSome(timeout_ms); },
       [&](std::string_view bytes) { framer.Feed(bytes); },
       [&]() -> Result<std::optional<std::string>> {
         std::optional<std::string> line = framer.Next();
         if (line && framer.overflow())
           return DeviceError(
               fmt::format("{}: garbage reply to '{}': '{}'", device, shown, Printable(*line)));
         return line;
       },
       [&]() -> Status {
         if (framer.pending() > 0)
           return DeviceError(
               fmt::format("{}: incomplete reply to '{}' within {} ms", device, shown, o.timeout_ms));
         return TimeoutError(fmt::format("{}: no reply to '{}' within {} ms", device, shown, o.timeout_ms));
       }});
}

dac::Command DacCommand(dac::Op op) {
  dac::Command c;
  c.op = op;
  return c;
}

// ---------------------------------------------------------------- UDAC/1 boards
class DacGalvo : public GalvoScanner {
 public:
  DacGalvo(SerialGalvoOptions o, std::unique_ptr<SerialLink> link)
      : o_(std::move(o)), link_(std::move(link)), clock_(o_.clock ? o_.clock : MakeSystemClock()) {
    name_ = "serial:" + o_.path + " (UDAC board)";
  }

  Status Init() {
    UMBRA_ASSIGN_OR_RETURN(dac::Reply id, Request(DacCommand(dac::Op::kId)));
    name_ = fmt::format("serial:{} (UDAC board {})", o_.path, id.id);
    UMBRA_ASSIGN_OR_RETURN(dac::Reply lim, Request(DacCommand(dac::Op::kLimits)));
    limits_ = Narrow(lim.limits, o_.limit_deg);
    return Status::Ok();
  }

  std::string Describe() const override { return name_; }
  GalvoLimits limits() const override { return limits_; }

  Status MoveToAngles(const MirrorAngles& target) override {
    UMBRA_RETURN_IF_ERROR(CheckLimits(target));
    dac::Command c = DacCommand(dac::Op::kMove);
    c.target = target;
    return Request(c).status();
  }

  Status WaitSettled() override {
    return PollSettled(o_, *clock_, name_, [&]() -> Result<bool> {
      UMBRA_ASSIGN_OR_RETURN(dac::Reply r, Request(DacCommand(dac::Op::kSettled)));
      return r.settled;
    });
  }

  Result<MirrorAngles> ReadPosition() override {
    UMBRA_ASSIGN_OR_RETURN(dac::Reply r, Request(DacCommand(dac::Op::kPosition)));
    return r.position;
  }

  Status Park() override {
    UMBRA_RETURN_IF_ERROR(Request(DacCommand(dac::Op::kPark)).status());
    return WaitSettled();
  }

  Status EmitMarker(int channel) override {
    if (channel < 1 || channel > 4)
      return InvalidArgumentError(fmt::format("{}: marker channel {} is outside 1..4", name_, channel));
    dac::Command c = DacCommand(dac::Op::kMark);
    c.channel = channel;
    return Request(c).status();
  }

 private:
  Result<dac::Reply> Request(const dac::Command& c) {
    const std::string request = dac::EncodeCommand(c, o_.checksum);
    const std::string shown = request.substr(0, request.size() - 1);
    UMBRA_RETURN_IF_ERROR(link_->DiscardInput().WithContext(name_));
    UMBRA_RETURN_IF_ERROR(link_->Write(request, o_.timeout_ms).WithContext(name_));
    UMBRA_ASSIGN_OR_RETURN(std::string line, ReadLineReply(*link_, *clock_, o_, name_, shown));
    Result<dac::Reply> reply = dac::ParseReply(line, c.op, o_.checksum);
    if (!reply.ok())
      return DeviceError(
          fmt::format("{}: garbage reply to '{}': {}", name_, shown, Printable(reply.status().message())));
    if (reply->kind == dac::Reply::Kind::kError)
      return DeviceError(
          fmt::format("{}: '{}' failed: error {} {}", name_, shown, reply->error_code, reply->error_message));
    return reply;
  }

  SerialGalvoOptions o_;
  std::unique_ptr<SerialLink> link_;
  std::shared_ptr<Clock> clock_;
  std::string name_;
  GalvoLimits limits_;
};

// ---------------------------------------------------------------- Optotune MR-E-2
class OptotuneGalvo : public GalvoScanner {
 public:
  OptotuneGalvo(SerialGalvoOptions o, std::unique_ptr<SerialLink> link, OptotuneMode mode)
      : o_(std::move(o)),
        link_(std::move(link)),
        mode_(mode),
        clock_(o_.clock ? o_.clock : MakeSystemClock()) {
    name_ = fmt::format("serial:{} (Optotune MR-E-2, {} mode)", o_.path,
                        mode_ == OptotuneMode::kSimple ? "simple" : "binary");
    const double fs = o_.full_scale_deg;
    limits_ = Narrow(GalvoLimits{-fs, fs, -fs, fs}, o_.limit_deg);
  }

  Status Init() {
    if (mode_ == OptotuneMode::kSimple) {
      UMBRA_RETURN_IF_ERROR(link_->DiscardInput().WithContext(name_));
      UMBRA_RETURN_IF_ERROR(link_->Write(optotune::kHandshake, o_.timeout_ms).WithContext(name_));
      UMBRA_ASSIGN_OR_RETURN(std::string line, ReadLineReply(*link_, *clock_, o_, name_, "Start"));
      if (line != "OK")
        return DeviceError(
            fmt::format("{}: handshake 'Start' answered '{}' instead of 'OK'", name_, Printable(line)));
    }
    UMBRA_ASSIGN_OR_RETURN(optotune::Response fw, Request({optotune::CommandId::kFirmwareId}));
    name_ = fmt::format("serial:{} (Optotune MR-E-2 firmware {}, {} mode)", o_.path, fw.firmware_id,
                        mode_ == OptotuneMode::kSimple ? "simple" : "binary");
    for (uint8_t ch = 0; ch < 2; ++ch)  // closed-loop XY control on both axes
      UMBRA_RETURN_IF_ERROR(
          Request({optotune::CommandId::kSetValue, ch, optotune::Register::kControlMode, 1.0f}).status());
    return Status::Ok();
  }

  std::string Describe() const override { return name_; }
  GalvoLimits limits() const override { return limits_; }

  Status MoveToAngles(const MirrorAngles& target) override {
    UMBRA_RETURN_IF_ERROR(CheckLimits(target));
    const float x = float(target.x_deg / o_.full_scale_deg), y = float(target.y_deg / o_.full_scale_deg);
    UMBRA_RETURN_IF_ERROR(
        Request({optotune::CommandId::kSetValue, 0, optotune::Register::kStaticInput, x}).status());
    return Request({optotune::CommandId::kSetValue, 1, optotune::Register::kStaticInput, y}).status();
  }

  Status WaitSettled() override {
    return PollSettled(o_, *clock_, name_, [&]() -> Result<bool> {
      UMBRA_ASSIGN_OR_RETURN(optotune::Response r, Request({optotune::CommandId::kStatus}));
      if (r.status & optotune::kStatusOverTemperature)
        return DeviceError(name_ + ": controller reports over-temperature");
      if (r.status & optotune::kStatusCoilOverload)
        return DeviceError(name_ + ": controller reports a coil overload");
      if (r.status & optotune::kStatusPositionSensorError)
        return DeviceError(name_ + ": controller reports a position-sensor error");
      return (r.status & optotune::kStatusSettled) != 0;
    });
  }

  Result<MirrorAngles> ReadPosition() override {
    MirrorAngles a;
    UMBRA_ASSIGN_OR_RETURN(optotune::Response x,
                           Request({optotune::CommandId::kGetValue, 0, optotune::Register::kPosition}));
    UMBRA_ASSIGN_OR_RETURN(optotune::Response y,
                           Request({optotune::CommandId::kGetValue, 1, optotune::Register::kPosition}));
    a.x_deg = double(x.value) * o_.full_scale_deg;
    a.y_deg = double(y.value) * o_.full_scale_deg;
    return a;
  }

  Status Park() override {
    UMBRA_RETURN_IF_ERROR(MoveToAngles({0.0, 0.0}));
    return WaitSettled();
  }

  Status EmitMarker(int channel) override {
    return UnimplementedError(name_ +
                              ": the MR-E-2 has no marker output; wire a scan-point trigger to the tagger");
  }

 private:
  Result<std::string> ReadFrame(const std::string& shown) {
    optotune::FrameDecoder decoder;
    return ReadUntilDeadline(
        *clock_, o_.timeout_ms,
        {[&](int timeout_ms) { return link_->ReadSome(timeout_ms); },
         [&](std::string_view bytes) { decoder.Feed(bytes); },
         [&]() -> Result<std::optional<std::string>> {
           Result<std::optional<std::string>> frame = decoder.Next();
           if (!frame.ok())
             return DeviceError(
                 fmt::format("{}: garbage reply to {}: {}", name_, shown, frame.status().message()));
           return frame;
         },
         [&]() -> Status {
           if (decoder.skipped_bytes() > 0)
             return DeviceError(fmt::format("{}: garbage reply to {}: {} bytes outside any frame", name_,
                                            shown, decoder.skipped_bytes()));
           return TimeoutError(fmt::format("{}: no reply to {} within {} ms", name_, shown, o_.timeout_ms));
         }});
  }

  Result<optotune::Response> Request(const optotune::Request& request) {
    const std::string shown = std::string("'") + optotune::CommandName(request.command) + "'";
    UMBRA_RETURN_IF_ERROR(link_->DiscardInput().WithContext(name_));
    Result<optotune::Response> response = Status(StatusCode::kInternal, "unset");
    if (mode_ == OptotuneMode::kSimple) {
      UMBRA_RETURN_IF_ERROR(
          link_->Write(optotune::EncodeTextRequest(request), o_.timeout_ms).WithContext(name_));
      UMBRA_ASSIGN_OR_RETURN(std::string line, ReadLineReply(*link_, *clock_, o_, name_,
                                                             optotune::CommandName(request.command)));
      response = optotune::ParseTextResponse(line, request);
    } else {
      UMBRA_RETURN_IF_ERROR(
          link_->Write(optotune::EncodeFrame(optotune::EncodeRequest(request)), o_.timeout_ms)
              .WithContext(name_));
      UMBRA_ASSIGN_OR_RETURN(std::string payload, ReadFrame(shown));
      response = optotune::DecodeResponse(payload, request);
    }
    if (!response.ok())
      return DeviceError(
          fmt::format("{}: garbage reply to {}: {}", name_, shown, Printable(response.status().message())));
    if (response->error != 0)
      return DeviceError(
          fmt::format("{}: {} failed: controller error {}", name_, shown, int(response->error)));
    return response;
  }

  SerialGalvoOptions o_;
  std::unique_ptr<SerialLink> link_;
  OptotuneMode mode_;
  std::shared_ptr<Clock> clock_;
  std::string name_;
  GalvoLimits limits_;
};

}  // namespace

Status SerialGalvoOptions::Validate() const {
  if (path.empty()) return InvalidArgumentError("serial galvo: no port path");
  if (baud <= 0) return InvalidArgumentError(fmt::format("serial:{}: baud {} must be positive", path, baud));
  if (timeout_ms <= 0 || settle_timeout_ms <= 0)
    return InvalidArgumentError(fmt::format("serial:{}: timeouts must be positive", path));
  if (!(full_scale_deg > 0))
    return InvalidArgumentError(fmt::format("serial:{}: full_scale_deg must be positive", path));
  return Status::Ok();
}

Result<std::unique_ptr<GalvoScanner>> OpenDacGalvo(const SerialGalvoOptions& options) {
  UMBRA_RETURN_IF_ERROR(options.Validate());
  UMBRA_ASSIGN_OR_RETURN(std::unique_ptr<SerialLink> link, SerialLink::Open(options.path, options.baud));
  auto galvo = std::make_unique<DacGalvo>(options, std::move(link));
  UMBRA_RETURN_IF_ERROR(galvo->Init());
  return std::unique_ptr<GalvoScanner>(std::move(galvo));
}

Result<std::unique_ptr<GalvoScanner>> OpenOptotuneGalvo(const SerialGalvoOptions& options,
                                                        OptotuneMode mode) {
  UMBRA_RETURN_IF_ERROR(options.Validate());
  UMBRA_ASSIGN_OR_RETURN(std::unique_ptr<SerialLink> link, SerialLink::Open(options.path, options.baud));
  auto galvo = std::make_unique<OptotuneGalvo>(options, std::move(link), mode);
  UMBRA_RETURN_IF_ERROR(galvo->Init());
  return std::unique_ptr<GalvoScanner>(std::move(galvo));
}

namespace {

// The settings every serial galvo has (`protocol` selects the backend), then the protocol's own.
std::vector<Capability> SerialCapabilities(const char* protocol, std::vector<Capability> own) {
  std::vector<Capability> c = {
      ChoiceSetting("protocol", "", {protocol}, "controller protocol (selects the backend)"),
      IntSetting("baud", "Bd", 300, 4000000, "115200", "baud rate (8N1, no flow control)"),
      IntSetting("timeout_ms", "ms", 1, 60000, "200", "reply timeout per request"),
      IntSetting("settle_timeout_ms", "ms", 1, 60000, "1000",
                 "give up waiting for the mirror to settle after this"),
      RealSetting("limit_deg", "deg", 0, 90, "0",
                  "narrow the controller's limits to +-this optical angle (0: keep)"),
  };
  c.insert(c.end(), own.begin(), own.end());
  return c;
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

}  // namespace

Backend DacGalvoBackend() {
  return {
      .kind = DeviceKind::kGalvo,
      .scheme = "serial",
      .protocol = "udac",
      .summary = "microcontroller DAC board speaking UDAC/1 (docs/devices.md)",
      .example = "serial:/dev/ttyACM0?protocol=udac&baud=115200",
      .capabilities =
          SerialCapabilities("udac", {FlagSetting("checksum", "false", "send and require *HH checksums")}),
      .open_galvo =
          [](const ConnectionString& c, const Settings& s, DeviceContext& ctx) {
            SerialGalvoOptions o = SerialOptions(c, s, ctx);
            o.checksum = s.flag("checksum");
            return OpenDacGalvo(o);
          },
  };
}

Backend OptotuneGalvoBackend() {
  return {
      .kind = DeviceKind::kGalvo,
      .scheme = "serial",
      .protocol = "optotune",
      .summary = "Optotune MR-E-2 mirror controller, simple (text) or binary framed mode",
      .example = "serial:/dev/ttyACM0?protocol=optotune&mode=binary",
      .capabilities = SerialCapabilities(
          "optotune",
          {ChoiceSetting("mode", "simple", {"simple", "binary"}, "protocol mode"),
           RealSetting("full_scale_deg", "deg", 0.1, 90, "25", "optical angle at normalised input 1")}),
      .open_galvo =
          [](const ConnectionString& c, const Settings& s, DeviceContext& ctx) {
            SerialGalvoOptions o = SerialOptions(c, s, ctx);
            o.full_scale_deg = s.number("full_scale_deg");
            return OpenOptotuneGalvo(
                o, s.text("mode") == "binary" ? OptotuneMode::kBinary : OptotuneMode::kSimple);
          },
  };
}

}  // namespace umbra::drivers
