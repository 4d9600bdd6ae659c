#include "drivers/usb/fpga_tagger_protocol.h"

#include <fmt/format.h>

namespace umbra::drivers::utt {

namespace {

void Put16(std::string* s, uint16_t v) { s->push_back(char(v & 0xFF)), s->push_back(char(v >> 8)); }
void Put32(std::string* s, uint32_t v) {
  for (int i = 0; i < 4; ++i) s->push_back(char((v >> (8 * i)) & 0xFF));
}
uint16_t Get16(std::string_view s, size_t at) { return uint16_t(uint8_t(s[at]) | (uint8_t(s[at + 1]) << 8)); }
uint32_t Get32(std::string_view s, size_t at) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= uint32_t(uint8_t(s[at + i])) << (8 * i);
  return v;
}

bool KnownOpcode(uint16_t op) {
  return (op >= 0x0001 && op <= 0x0004) || (op >= 0x0010 && op <= 0x0016) || op == 0x0020 || op == 0x0021 ||
         (op >= 0x0030 && op <= 0x0032);
}

}  // namespace

const char* OpcodeName(Opcode op) {
  switch (op) {
    case Opcode::kGetVersion:
      return "GET_VERSION";
    case Opcode::kGetNumChannels:
      return "GET_NUM_CHANNELS";
    case Opcode::kGetBaseResolutionFs:
      return "GET_BASE_RESOLUTION_FS";
    case Opcode::kGetSerial:
      return "GET_SERIAL";
    case Opcode::kSetMode:
      return "SET_MODE";
    case Opcode::kSetSyncDivider:
      return "SET_SYNC_DIVIDER";
    case Opcode::kSetBinning:
      return "SET_BINNING";
    case Opcode::kSetSyncOffset:
      return "SET_SYNC_OFFSET";
    case Opcode::kSetChannelOffset:
      return "SET_CHANNEL_OFFSET";
    case Opcode::kSetChannelEnable:
      return "SET_CHANNEL_ENABLE";
    case Opcode::kSetMarkerEnable:
      return "SET_MARKER_ENABLE";
    case Opcode::kStart:
      return "START";
    case Opcode::kStop:
      return "STOP";
    case Opcode::kGetSyncRate:
      return "GET_SYNC_RATE";
    case Opcode::kGetCountRate:
      return "GET_COUNT_RATE";
    case Opcode::kGetFlags:
      return "GET_FLAGS";
  }
  return "?";
}

const char* ReplyStatusName(uint32_t status) {
  switch (ReplyStatus(status)) {
    case ReplyStatus::kOk:
      return "ok";
    case ReplyStatus::kUnknownOpcode:
      return "unknown opcode";
    case ReplyStatus::kBadArgument:
      return "bad argument";
    case ReplyStatus::kBusy:
      return "busy (measurement running)";
    case ReplyStatus::kHardware:
      return "hardware fault";
  }
  return "unknown status";
}

std::string EncodeCommand(const Command& c) {
  std::string s;
  Put32(&s, kMagic), Put16(&s, uint16_t(c.opcode)), Put16(&s, c.sequence), Put32(&s, c.arg0),
      Put32(&s, c.arg1);
  return s;
}

Result<Command> DecodeCommand(std::string_view b) {
  if (b.size() != kPacketSize)
    return FormatError(fmt::format("UTT command: {} bytes, expected 16", b.size()));
  if (Get32(b, 0) != kMagic) return FormatError(fmt::format("UTT command: bad magic 0x{:08x}", Get32(b, 0)));
  const uint16_t op = Get16(b, 4);
  if (!KnownOpcode(op)) return NotFoundError(fmt::format("UTT command: unknown opcode 0x{:04x}", op));
  return Command{Opcode(op), Get16(b, 6), Get32(b, 8), Get32(b, 12)};
}

std::string EncodeReply(const Reply& r) {
  std::string s;
  Put32(&s, kMagic), Put16(&s, uint16_t(uint16_t(r.opcode) | 0x8000)), Put16(&s, r.sequence),
      Put32(&s, r.status), Put32(&s, r.value);
  return s;
}

Result<Reply> DecodeReply(std::string_view b, const Command& c) {
  if (b.size() != kPacketSize)
    return FormatError(fmt::format("UTT reply to {}: {} bytes, expected 16", OpcodeName(c.opcode), b.size()));
  if (Get32(b, 0) != kMagic)
    return FormatError(fmt::format("UTT reply to {}: bad magic 0x{:08x}", OpcodeName(c.opcode), Get32(b, 0)));
  const uint16_t op = Get16(b, 4);
  if (op != (uint16_t(c.opcode) | 0x8000) || Get16(b, 6) != c.sequence)
    return FormatError(fmt::format("UTT reply to {} #{}: answers opcode 0x{:04x} #{}", OpcodeName(c.opcode),
                                   c.sequence, op, Get16(b, 6)));
  return Reply{c.opcode, c.sequence, Get32(b, 8), Get32(b, 12)};
}

void RecordAssembler::Feed(std::string_view bytes, std::vector<uint32_t>* records) {
  size_t i = 0;
  if (!partial_.empty()) {
    while (partial_.size() < 4 && i < bytes.size()) partial_.push_back(bytes[i++]);
    if (partial_.size() < 4) return;
    records->push_back(Get32(partial_, 0));
    partial_.clear();
  }
  const size_t whole = (bytes.size() - i) / 4;
  records->reserve(records->size() + whole);
  for (size_t k = 0; k < whole; ++k, i += 4) records->push_back(Get32(bytes, i));
  partial_.assign(bytes.substr(i));
}

}  // namespace umbra::drivers::utt
