#include "core/tttr/event_codec.h"

#include <fmt/format.h>

namespace umbra::tttr {

int DemoChannel(RecordLayout layout, std::uint8_t channel_field) {
  return layout == RecordLayout::kHydraHarpT2 ? channel_field + 1 : channel_field;
}

int ChannelField(RecordLayout layout, int demo_channel) {
  const int field = layout == RecordLayout::kHydraHarpT2 ? demo_channel - 1 : demo_channel;
  return field < 0 ? -1 : field;
}

Status EventEncoder::AppendOverflows(std::uint64_t count, std::vector<std::uint32_t>* out) {
  const std::uint64_t max = MaxOverflowCount(format_);
  while (count > 0) {
    const std::uint64_t n = count < max ? count : max;
    RawRecord raw;
    raw.kind = RecordKind::kOverflow;
    raw.time = format_.counted_overflows ? static_cast<std::uint32_t>(n) : 0;
    UMBRA_ASSIGN_OR_RETURN(const std::uint32_t record, EncodeRecord(format_.layout, raw));
    out->push_back(record);
    overflows_ += n;
    count -= n;
  }
  return Status::Ok();
}

Status EventEncoder::Append(const Event& e, std::vector<std::uint32_t>* out) {
  if (e.kind == RecordKind::kOverflow) return AppendOverflows(e.overflows, out);
  if (e.kind == RecordKind::kInvalid) return InvalidArgumentError("cannot encode an invalid event");
  const std::uint64_t base = overflows_ * format_.wrap_period;
  if (e.time < base) {
    return InvalidArgumentError(
        fmt::format("event at time {} lies before the current overflow period (starts at {})", e.time, base));
  }
  const std::uint64_t wraps = (e.time - base) / format_.wrap_period;
  if (wraps > 0) UMBRA_RETURN_IF_ERROR(AppendOverflows(wraps, out));
  RawRecord raw;
  raw.kind = e.kind;
  raw.time = static_cast<std::uint32_t>(e.time - overflows_ * format_.wrap_period);
  raw.dtime = e.dtime;
  raw.markers = e.markers;
  if (e.kind == RecordKind::kPhoton) {
    const int field = ChannelField(format_.layout, e.channel);
    if (field < 0 || field > 0xFF)
      return InvalidArgumentError(fmt::format("channel {} has no record field", e.channel));
    raw.channel = static_cast<std::uint8_t>(field);
  }
  if (format_.layout == RecordLayout::kPicoHarpT2 && e.kind == RecordKind::kMarker &&
      (raw.time & 0xF) != (e.markers & 0xF)) {
    // PicoHarp T2 markers carry their bits in the low 4 time bits (the demo keeps them in the time).
    raw.time = (raw.time & ~0xFu) | (e.markers & 0xF);
  }
  UMBRA_ASSIGN_OR_RETURN(const std::uint32_t record, EncodeRecord(format_.layout, raw));
  out->push_back(record);
  return Status::Ok();
}

}  // namespace umbra::tttr
