// The Umbra DAC protocol ("UDAC/1"): a small line-based ASCII protocol for microcontroller boards that drive
// a galvo through a two-channel DAC (docs/devices.md has the full write-up). Pure: commands to bytes,
// reply lines to values, and the device side (request lines to commands) for firmware and simulators.
//
//   host -> board            board -> host
//   ID?                      ID <vendor>,<model>,<serial>,<firmware>
//   LIM?                     LIM <x_min> <x_max> <y_min> <y_max>        (optical degrees)
//   MOVE <x_deg> <y_deg>     OK
//   POS?                     POS <x_deg> <y_deg>
//   SETTLED?                 SETTLED 0|1
//   PARK                     OK
//   MARK <channel>           OK                                         (TTL pulse on marker output 1..4)
//   any failure              ERR <code> <message>
// Lines end in '\n' (a preceding '\r' is ignored). Optional checksum: "<line>*HH", HH the XOR of the bytes
// before '*' as two upper-case hex digits; a board answers with a checksum when the request had one.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "core/status.h"
#include "drivers/galvo_scanner.h"

namespace umbra::drivers::dac {

enum class Op { kId, kLimits, kMove, kPosition, kSettled, kPark, kMark };
const char* OpName(Op op);

// ERR codes.
enum class ErrorCode { kUnknownCommand = 1, kBadArgument = 2, kOutOfRange = 3, kChecksum = 4, kHardware = 5 };

struct Command {
  Op op = Op::kId;
  MirrorAngles target;  // kMove
  int channel = 1;      // kMark
};

struct Reply {
  enum class Kind { kOk, kId, kLimits, kPosition, kSettled, kError } kind = Kind::kOk;
  std::string id;         // kId
  GalvoLimits limits;     // kLimits
  MirrorAngles position;  // kPosition
  bool settled = false;   // kSettled
  int error_code = 0;     // kError
  std::string error_message;
};

// XOR of the bytes, as used by the "*HH" suffix.
unsigned char Checksum(std::string_view text);
// Appends "*HH" (when `checksum`) and "\n".
std::string Frame(const std::string& line, bool checksum);
// Strips and checks a "*HH" suffix; `had_checksum` tells whether there was one. FormatError on mismatch.
Result<std::string> Unframe(std::string_view line, bool* had_checksum);

// Host side.
std::string EncodeCommand(const Command& command, bool checksum);
// Parses a reply line (without '\n') to `command`. `require_checksum` rejects a line without one.
// Errors are FormatError with the line quoted; an "ERR" line parses fine (kind kError).
Result<Reply> ParseReply(std::string_view line, Op command, bool require_checksum);

// Device side.
Result<Command> ParseCommand(std::string_view line_without_checksum);
std::string EncodeReply(const Reply& reply, bool checksum);

}  // namespace umbra::drivers::dac
