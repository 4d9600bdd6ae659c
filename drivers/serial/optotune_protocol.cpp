#include "drivers/serial/optotune_protocol.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <sstream>
#include <vector>

#include "core/little_endian.h"

namespace umbra::drivers::optotune {

namespace {

bool KnownCommand(uint8_t c) { return c == 0x01 || c == 0x02 || c == 0x10 || c == 0x11; }
bool KnownRegister(uint16_t r) { return r >= 0x0100 && r <= 0x0102; }

std::string Hex(std::string_view bytes) {
  std::string out;
  for (char c : bytes) out += fmt::format("{:02x}", uint8_t(c));
  return out;
}

std::vector<std::string> Words(std::string_view line) {
  std::istringstream in{std::string(line)};
  std::vector<std::string> w;
  std::string s;
  while (in >> s) w.push_back(s);
  return w;
}

template <typename T>
bool Parse(const std::string& s, T* v, int base = 10) {
  const char* end = s.data() + s.size();
  std::from_chars_result r;
  if constexpr (std::is_floating_point_v<T>)
    r = std::from_chars(s.data(), end, *v);
  else
    r = std::from_chars(s.data(), end, *v, base);
  return r.ec == std::errc() && r.ptr == end;
}

}  // namespace

const char* CommandName(CommandId id) {
  switch (id) {
    case CommandId::kFirmwareId:
      return "firmware id";
    case CommandId::kStatus:
      return "status";
    case CommandId::kSetValue:
      return "set value";
    case CommandId::kGetValue:
      return "get value";
  }
  return "?";
}

uint16_t Crc16(std::string_view bytes) {
  uint16_t crc = 0;
  for (char c : bytes) {
    crc ^= uint8_t(c);
    for (int k = 0; k < 8; ++k) crc = (crc & 1) ? uint16_t((crc >> 1) ^ 0xA001) : uint16_t(crc >> 1);
  }
  return crc;
}

std::string EncodeFrame(std::string_view payload) {
  std::string body(payload);
  AppendLittleEndian<uint16_t>(&body, Crc16(payload));
  std::string frame(1, char(kSof));
  for (char c : body) {
    const uint8_t b = uint8_t(c);
    if (b == kSof || b == kEof || b == kEsc) {
      frame.push_back(char(kEsc));
      frame.push_back(char(b ^ kEscXor));
    } else {
      frame.push_back(c);
    }
  }
  frame.push_back(char(kEof));
  return frame;
}

Result<std::optional<std::string>> FrameDecoder::Next() {
  const size_t sof = buffer_.find(char(kSof));
  if (sof == std::string::npos) {
    skipped_ += buffer_.size();
    buffer_.clear();
    return std::optional<std::string>();
  }
  skipped_ += sof;
  buffer_.erase(0, sof);
  const size_t eof = buffer_.find(char(kEof), 1);
  if (eof == std::string::npos) {
    if (buffer_.size() > 2 * (kMaxPayload + 2) + 2) {
      buffer_.erase(0, 1);
      return FormatError("binary frame: no end-of-frame byte within the maximum frame length");
    }
    return std::optional<std::string>();
  }
  const std::string raw = buffer_.substr(1, eof - 1);
  buffer_.erase(0, eof + 1);
  std::string body;
  for (size_t i = 0; i < raw.size(); ++i) {
    const uint8_t b = uint8_t(raw[i]);
    if (b == kSof) return FormatError(fmt::format("binary frame {}: start byte inside a frame", Hex(raw)));
    if (b == kEsc) {
      if (i + 1 == raw.size())
        return FormatError(fmt::format("binary frame {}: dangling escape byte", Hex(raw)));
      body.push_back(char(uint8_t(raw[++i]) ^ kEscXor));
    } else {
      body.push_back(char(b));
    }
  }
  if (body.size() < 3) return FormatError(fmt::format("binary frame {}: too short for a CRC", Hex(raw)));
  if (body.size() > kMaxPayload + 2)
    return FormatError(fmt::format("binary frame {}: payload too long", Hex(raw)));
  const std::string payload = body.substr(0, body.size() - 2);
  const uint16_t crc = LoadLittleEndian<uint16_t>(body, body.size() - 2);
  if (crc != Crc16(payload))
    return FormatError(
        fmt::format("binary frame {}: CRC {:04x} does not match {:04x}", Hex(raw), crc, Crc16(payload)));
  return std::optional<std::string>(payload);
}

// Request payload: command u8, channel u8, register u16 LE [, value f32 LE for set].
std::string EncodeRequest(const Request& r) {
  std::string p;
  p.push_back(char(r.command));
  if (r.command == CommandId::kSetValue || r.command == CommandId::kGetValue) {
    p.push_back(char(r.channel));
    AppendLittleEndian<uint16_t>(&p, uint16_t(r.reg));
    if (r.command == CommandId::kSetValue) AppendLittleEndian<float>(&p, r.value);
  }
  return p;
}

Result<Request> DecodeRequest(std::string_view p) {
  if (p.empty() || !KnownCommand(uint8_t(p[0])))
    return FormatError(fmt::format("request {}: unknown command", Hex(p)));
  Request r;
  r.command = CommandId(uint8_t(p[0]));
  const size_t need = r.command == CommandId::kSetValue ? 8 : r.command == CommandId::kGetValue ? 4 : 1;
  if (p.size() != need) return FormatError(fmt::format("request {}: expected {} bytes", Hex(p), need));
  if (need >= 4) {
    r.channel = uint8_t(p[1]);
    const uint16_t reg = LoadLittleEndian<uint16_t>(p, 2);
    if (!KnownRegister(reg))
      return FormatError(fmt::format("request {}: unknown register 0x{:04x}", Hex(p), reg));
    r.reg = Register(reg);
  }
  if (need == 8) r.value = LoadLittleEndian<float>(p, 4);
  return r;
}

// Response payload: command | 0x80, error u8, then firmware id text / status u32 / value f32.
std::string EncodeResponse(const Response& r) {
  std::string p;
  p.push_back(char(uint8_t(r.command) | 0x80));
  p.push_back(char(r.error));
  if (r.error != 0) return p;
  if (r.command == CommandId::kFirmwareId) p += r.firmware_id.substr(0, kMaxPayload - 2);
  if (r.command == CommandId::kStatus) AppendLittleEndian<uint32_t>(&p, r.status);
  if (r.command == CommandId::kGetValue) AppendLittleEndian<float>(&p, r.value);
  return p;
}

Result<Response> DecodeResponse(std::string_view p, const Request& request) {
  if (p.size() < 2) return FormatError(fmt::format("response {}: too short", Hex(p)));
  if (uint8_t(p[0]) != (uint8_t(request.command) | 0x80))
    return FormatError(
        fmt::format("response {}: does not answer the {} request", Hex(p), CommandName(request.command)));
  Response r;
  r.command = request.command;
  r.error = uint8_t(p[1]);
  if (r.error != 0) return r;
  const std::string_view data = p.substr(2);
  switch (r.command) {
    case CommandId::kFirmwareId:
      r.firmware_id = std::string(data);
      break;
    case CommandId::kStatus:
      if (data.size() != 4) return FormatError(fmt::format("response {}: status needs 4 bytes", Hex(p)));
      r.status = LoadLittleEndian<uint32_t>(data, 0);
      break;
    case CommandId::kGetValue:
      if (data.size() != 4) return FormatError(fmt::format("response {}: value needs 4 bytes", Hex(p)));
      r.value = LoadLittleEndian<float>(data, 0);
      if (!std::isfinite(r.value))
        return FormatError(fmt::format("response {}: value is not finite", Hex(p)));
      break;
    case CommandId::kSetValue:
      if (!data.empty()) return FormatError(fmt::format("response {}: unexpected data", Hex(p)));
      break;
  }
  return r;
}

// Text mode: "GETFWID", "GETSTATUS", "SETVALUE <ch> <reg hex> <value>", "GETVALUE <ch> <reg hex>".
std::string EncodeTextRequest(const Request& r) {
  switch (r.command) {
    case CommandId::kFirmwareId:
      return "GETFWID\r\n";
    case CommandId::kStatus:
      return "GETSTATUS\r\n";
    case CommandId::kSetValue:
      return fmt::format("SETVALUE {} 0x{:04X} {:.7g}\r\n", r.channel, uint16_t(r.reg), r.value);
    case CommandId::kGetValue:
      return fmt::format("GETVALUE {} 0x{:04X}\r\n", r.channel, uint16_t(r.reg));
  }
  return "\r\n";
}

Result<Response> ParseTextResponse(std::string_view line, const Request& request) {
  const std::vector<std::string> w = Words(line);
  auto bad = [&](const std::string& why) {
    return FormatError(fmt::format("reply '{}' to {}: {}", line, CommandName(request.command), why));
  };
  if (w.empty()) return bad("empty line");
  Response r;
  r.command = request.command;
  if (w[0] == "ERROR") {
    int code = 0;
    if (w.size() != 2 || !Parse(w[1], &code) || code <= 0 || code > 255) return bad("malformed ERROR line");
    r.error = uint8_t(code);
    return r;
  }
  switch (request.command) {
    case CommandId::kFirmwareId:
      if (w[0] != "FWID" || w.size() < 2) return bad("expected 'FWID <text>'");
      r.firmware_id = std::string(line.substr(line.find_first_not_of(' ', 4)));
      return r;
    case CommandId::kStatus:
      if (w[0] != "STATUS" || w.size() != 2 || w[1].rfind("0x", 0) != 0 ||
          !Parse(w[1].substr(2), &r.status, 16))
        return bad("expected 'STATUS 0x<hex>'");
      return r;
    case CommandId::kSetValue:
      if (w.size() != 1 || w[0] != "OK") return bad("expected 'OK'");
      return r;
    case CommandId::kGetValue:
      if (w[0] != "VALUE" || w.size() != 2 || !Parse(w[1], &r.value) || !std::isfinite(r.value))
        return bad("expected 'VALUE <number>'");
      return r;
  }
  return bad("unexpected");
}

Result<Request> ParseTextRequest(std::string_view line) {
  const std::vector<std::string> w = Words(line);
  auto bad = [&](const std::string& why) { return FormatError(fmt::format("request '{}': {}", line, why)); };
  if (w.empty()) return bad("empty");
  Request r;
  if (w[0] == "GETFWID" && w.size() == 1) return (r.command = CommandId::kFirmwareId, r);
  if (w[0] == "GETSTATUS" && w.size() == 1) return (r.command = CommandId::kStatus, r);
  const bool set = w[0] == "SETVALUE", get = w[0] == "GETVALUE";
  if (!set && !get) return bad("unknown command");
  if (w.size() != (set ? 4u : 3u)) return bad("wrong number of arguments");
  int channel = 0;
  uint16_t reg = 0;
  if (!Parse(w[1], &channel) || channel < 0 || channel > 255) return bad("bad channel");
  if (w[2].rfind("0x", 0) != 0 || !Parse(w[2].substr(2), &reg, 16) || !KnownRegister(reg))
    return bad("bad register");
  r.command = set ? CommandId::kSetValue : CommandId::kGetValue;
  r.channel = uint8_t(channel);
  r.reg = Register(reg);
  if (set && (!Parse(w[3], &r.value) || !std::isfinite(r.value))) return bad("bad value");
  return r;
}

std::string EncodeTextResponse(const Response& r) {
  if (r.error != 0) return fmt::format("ERROR {}\r\n", r.error);
  switch (r.command) {
    case CommandId::kFirmwareId:
      return "FWID " + r.firmware_id + "\r\n";
    case CommandId::kStatus:
      return fmt::format("STATUS 0x{:08X}\r\n", r.status);
    case CommandId::kSetValue:
      return "OK\r\n";
    case CommandId::kGetValue:
      return fmt::format("VALUE {:.7g}\r\n", r.value);
  }
  return "\r\n";
}

}  // namespace umbra::drivers::optotune
