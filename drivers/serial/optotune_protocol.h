// Optotune MR-E-2 mirror controller protocol, both modes (docs/devices.md describes the bytes):
//  - simple (text) mode: "\r\n"-terminated ASCII request lines after the "Start" -> "OK" handshake;
//  - binary framed mode: SOF 0x7E, payload + CRC-16/ARC (little-endian), EOF 0x7D; a payload byte equal
//    to SOF, EOF or ESC (0x7C) is sent as ESC followed by the byte XOR 0x20.
// Commands: firmware id, status word, set / get the value of a channel's registers (the static input
// register sets the mirror position in closed-loop XY mode as a normalised value in [-1, 1]).
// Pure: requests to bytes and bytes to responses, for the host and (for simulators) the device side.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "core/status.h"

namespace umbra::drivers::optotune {

inline constexpr uint8_t kSof = 0x7E;
inline constexpr uint8_t kEof = 0x7D;
inline constexpr uint8_t kEsc = 0x7C;
inline constexpr uint8_t kEscXor = 0x20;
inline constexpr size_t kMaxPayload = 64;

enum class CommandId : uint8_t { kFirmwareId = 0x01, kStatus = 0x02, kSetValue = 0x10, kGetValue = 0x11 };
const char* CommandName(CommandId id);

// Per-channel registers (channel 0 = x, 1 = y).
enum class Register : uint16_t {
  kStaticInput = 0x0100,  // target position, normalised [-1, 1] (closed-loop XY)
  kPosition = 0x0101,     // measured position from the position sensor, normalised
  kControlMode = 0x0102,  // 0 current (open loop), 1 XY (closed loop)
};

// Status word bits.
inline constexpr uint32_t kStatusSettled = 1u << 0;
inline constexpr uint32_t kStatusOverTemperature = 1u << 1;
inline constexpr uint32_t kStatusCoilOverload = 1u << 2;
inline constexpr uint32_t kStatusPositionSensorError = 1u << 3;

struct Request {
  CommandId command = CommandId::kFirmwareId;
  uint8_t channel = 0;
  Register reg = Register::kStaticInput;
  float value = 0.0f;  // kSetValue
};

struct Response {
  CommandId command = CommandId::kFirmwareId;
  uint8_t error = 0;        // 0 = ok; otherwise the controller's error code
  std::string firmware_id;  // kFirmwareId
  uint32_t status = 0;      // kStatus
  float value = 0.0f;       // kGetValue
};

// CRC-16/ARC: polynomial 0x8005 reflected (0xA001), initial value 0, no final XOR; CRC("123456789") = 0xBB3D.
uint16_t Crc16(std::string_view bytes);

// --- binary framed mode
std::string EncodeFrame(std::string_view payload);
// Accumulates bytes and yields checked payloads. Bytes outside SOF..EOF are skipped (and counted).
class FrameDecoder {
 public:
  void Feed(std::string_view bytes) { buffer_.append(bytes); }
  // A payload, nullopt when no complete frame is buffered, or FormatError for a frame that failed the CRC,
  // had a dangling escape or was too long (that frame is dropped; decoding continues after it).
  Result<std::optional<std::string>> Next();
  size_t skipped_bytes() const { return skipped_; }

 private:
  std::string buffer_;
  size_t skipped_ = 0;
};

std::string EncodeRequest(const Request& request);  // payload
Result<Request> DecodeRequest(std::string_view payload);
std::string EncodeResponse(const Response& response);  // payload
// Checks the response answers `request` (FormatError otherwise).
Result<Response> DecodeResponse(std::string_view payload, const Request& request);

// --- simple (text) mode
inline constexpr const char* kHandshake = "Start\r\n";
std::string EncodeTextRequest(const Request& request);
Result<Response> ParseTextResponse(std::string_view line, const Request& request);
Result<Request> ParseTextRequest(std::string_view line);
std::string EncodeTextResponse(const Response& response);

}  // namespace umbra::drivers::optotune
