#include "drivers/usb/fpga_tagger_protocol.h"

#include <fmt/format.h>

#include "core/little_endian.h"

namespace umbra::drivers::utt {

namespace {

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
  AppendLittleEndian<uint32_t>(&s, kMagic), AppendLittleEndian<uint16_t>(&s, uint16_t(c.opcode)),
      AppendLittleEndian<uint16_t>(&s, c.sequence), AppendLittleEndian<uint32_t>(&s, c.arg0),
      AppendLittleEndian<uint32_t>(&s, c.arg1);
  return s;
}

Result<Command> DecodeCommand(std::string_view b) {
  if (b.size() != kPacketSize)
    return FormatError(fmt::format("UTT command: {} bytes, expected 16", b.size()));
  if (LoadLittleEndian<uint32_t>(b, 0) != kMagic)
    return FormatError(fmt::format("UTT command: bad magic 0x{:08x}", LoadLittleEndian<uint32_t>(b, 0)));
  const uint16_t op = LoadLittleEndian<uint16_t>(b, 4);
  if (!KnownOpcode(op)) return NotFoundError(fmt::format("UTT command: unknown opcode 0x{:04x}", op));
  return Command{Opcode(op), LoadLittleEndian<uint16_t>(b, 6), LoadLittleEndian<uint32_t>(b, 8),
                 LoadLittleEndian<uint32_t>(b, 12)};
}

std::string EncodeReply(const Reply& r) {
  std::string s;
  AppendLittleEndian<uint32_t>(&s, kMagic),
      AppendLittleEndian<uint16_t>(&s, uint16_t(uint16_t(r.opcode) | 0x8000)),
      AppendLittleEndian<uint16_t>(&s, r.sequence), AppendLittleEndian<uint32_t>(&s, r.status),
      AppendLittleEndian<uint32_t>(&s, r.value);
  return s;
}

Result<Reply> DecodeReply(std::string_view b, const Command& c) {
  if (b.size() != kPacketSize)
    return FormatError(fmt::format("UTT reply to {}: {} bytes, expected 16", OpcodeName(c.opcode), b.size()));
  if (LoadLittleEndian<uint32_t>(b, 0) != kMagic)
    return FormatError(fmt::format("UTT reply to {}: bad magic 0x{:08x}", OpcodeName(c.opcode),
                                   LoadLittleEndian<uint32_t>(b, 0)));
  const uint16_t op = LoadLittleEndian<uint16_t>(b, 4);
  if (op != (uint16_t(c.opcode) | 0x8000) || LoadLittleEndian<uint16_t>(b, 6) != c.sequence)
    return FormatError(fmt::format("UTT reply to {} #{}: answers opcode 0x{:04x} #{}", OpcodeName(c.opcode),
                                   c.sequence, op, LoadLittleEndian<uint16_t>(b, 6)));
  return Reply{c.opcode, c.sequence, LoadLittleEndian<uint32_t>(b, 8), LoadLittleEndian<uint32_t>(b, 12)};
}

void RecordAssembler::Feed(std::string_view bytes, std::vector<uint32_t>* records) {
  size_t i = 0;
  if (!partial_.empty()) {
    while (partial_.size() < 4 && i < bytes.size()) partial_.push_back(bytes[i++]);
    if (partial_.size() < 4) return;
    records->push_back(LoadLittleEndian<uint32_t>(partial_, 0));
    partial_.clear();
  }
  const size_t whole = (bytes.size() - i) / 4;
  records->reserve(records->size() + whole);
  for (size_t k = 0; k < whole; ++k, i += 4) records->push_back(LoadLittleEndian<uint32_t>(bytes, i));
  partial_.assign(bytes.substr(i));
}

}  // namespace umbra::drivers::utt
