// UTT/1: the control protocol of USB FPGA time taggers that stream 32-bit records in the PicoQuant
// "generic" T2/T3 layout (MultiHarp record types). docs/devices.md has the write-up. Pure: commands to
// bytes, bytes to replies, and the record reassembly of the bulk stream.
//
// Endpoints: 0x01 bulk OUT commands, 0x81 bulk IN replies, 0x82 bulk IN records.
// Command (16 bytes, little-endian): magic 'UTT1' u32 | opcode u16 | sequence u16 | arg0 u32 | arg1 u32
// Reply   (16 bytes, little-endian): magic 'UTT1' u32 | opcode|0x8000 u16 | sequence u16 | status u32 | value
// u32
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/status.h"

namespace umbra::drivers::utt {

inline constexpr uint32_t kMagic = 0x31545455;  // "UTT1" in little-endian byte order
inline constexpr size_t kPacketSize = 16;
inline constexpr uint8_t kCommandEndpoint = 0x01;
inline constexpr uint8_t kReplyEndpoint = 0x81;
inline constexpr uint8_t kRecordEndpoint = 0x82;
inline constexpr uint32_t kProtocolVersion = 1;

enum class Opcode : uint16_t {
  kGetVersion = 0x0001,           // -> protocol version (1)
  kGetNumChannels = 0x0002,       // -> number of detector inputs
  kGetBaseResolutionFs = 0x0003,  // -> base resolution in femtoseconds
  kGetSerial = 0x0004,            // -> serial number
  kSetMode = 0x0010,              // arg0 = 2 (T2) | 3 (T3)
  kSetSyncDivider = 0x0011,       // arg0 = 1, 2, 4, ..., 16
  kSetBinning = 0x0012,           // arg0 = T3 resolution exponent: base * 2^arg0
  kSetSyncOffset = 0x0013,        // arg0 = int32 ps
  kSetChannelOffset = 0x0014,     // arg0 = channel, arg1 = int32 ps
  kSetChannelEnable = 0x0015,     // arg0 = channel, arg1 = 0 | 1
  kSetMarkerEnable = 0x0016,      // arg0 = bit mask of markers 1..4 (bit 0 = marker 1)
  kStart = 0x0020,
  kStop = 0x0021,
  kGetSyncRate = 0x0030,   // -> Hz (after the divider)
  kGetCountRate = 0x0031,  // arg0 = channel -> Hz
  kGetFlags = 0x0032,      // -> kFlag* bits
};
const char* OpcodeName(Opcode op);

// Reply status codes.
enum class ReplyStatus : uint32_t { kOk = 0, kUnknownOpcode = 1, kBadArgument = 2, kBusy = 3, kHardware = 4 };
const char* ReplyStatusName(uint32_t status);

// GET_FLAGS bits.
inline constexpr uint32_t kFlagFifoOverflow = 1u << 0;
inline constexpr uint32_t kFlagSyncLost = 1u << 1;

struct Command {
  Opcode opcode = Opcode::kGetVersion;
  uint16_t sequence = 0;
  uint32_t arg0 = 0;
  uint32_t arg1 = 0;
};

struct Reply {
  Opcode opcode = Opcode::kGetVersion;
  uint16_t sequence = 0;
  uint32_t status = 0;
  uint32_t value = 0;
};

std::string EncodeCommand(const Command& command);
Result<Command> DecodeCommand(std::string_view bytes);  // device side
std::string EncodeReply(const Reply& reply);            // device side
// Checks magic, length, that it answers `command` (opcode and sequence). FormatError otherwise.
Result<Reply> DecodeReply(std::string_view bytes, const Command& command);

// Reassembles little-endian 32-bit records from bulk transfers of any length.
class RecordAssembler {
 public:
  void Feed(std::string_view bytes, std::vector<uint32_t>* records);
  size_t pending_bytes() const { return partial_.size(); }

 private:
  std::string partial_;
};

}  // namespace umbra::drivers::utt
