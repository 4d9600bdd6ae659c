#include "core/tttr/record_codec.h"

#include <fmt/format.h>

namespace umbra::tttr {
namespace {

Status FieldTooLarge(const char* field, std::uint64_t value, std::uint64_t max) {
  return InvalidArgumentError(
      fmt::format("record field '{}' = {} exceeds the layout's maximum {}", field, value, max));
}

}  // namespace

const char* RecordKindName(RecordKind kind) {
  switch (kind) {
    case RecordKind::kPhoton:
      return "photon";
    case RecordKind::kSync:
      return "sync";
    case RecordKind::kMarker:
      return "marker";
    case RecordKind::kOverflow:
      return "overflow";
    case RecordKind::kInvalid:
      return "invalid";
  }
  return "invalid";
}

namespace {

// The largest value of each layout's timetag/nsync field and of its dtime field (0: none).
struct FieldMaxima {
  std::uint32_t time, dtime;
};
FieldMaxima Maxima(RecordLayout layout) {
  switch (layout) {
    case RecordLayout::kPicoHarpT2:
      return {0x0FFFFFFFu, 0};
    case RecordLayout::kPicoHarpT3:
      return {0xFFFFu, 0xFFFu};
    case RecordLayout::kHydraHarpT2:
      return {0x1FFFFFFu, 0};
    case RecordLayout::kHydraHarpT3:
      return {0x3FFu, 0x7FFFu};
  }
  return {0, 0};
}

}  // namespace

std::uint32_t MaxTimeField(RecordLayout layout) { return Maxima(layout).time; }

std::uint32_t MaxDtime(RecordLayout layout) { return Maxima(layout).dtime; }

std::uint32_t MaxOverflowCount(const RecordFormat& format) {
  return format.counted_overflows ? MaxTimeField(format.layout) : 1;
}

Result<std::uint32_t> EncodeRecord(RecordLayout layout, const RawRecord& f) {
  if (f.time > MaxTimeField(layout)) return FieldTooLarge("time", f.time, MaxTimeField(layout));
  if (f.kind == RecordKind::kInvalid) return InvalidArgumentError("cannot encode an invalid record");
  switch (layout) {
    case RecordLayout::kPicoHarpT2:
      switch (f.kind) {
        case RecordKind::kPhoton:
          if (f.channel > kPicoHarpMaxChannel)
            return FieldTooLarge("channel", f.channel, kPicoHarpMaxChannel);
          return (std::uint32_t{f.channel} << 28) | f.time;
        case RecordKind::kMarker:
          if (f.markers == 0 || f.markers > 0xF) return FieldTooLarge("markers", f.markers, 0xF);
          return 0xF0000000u | (f.time & ~0xFu) | f.markers;
        case RecordKind::kOverflow:
          if ((f.time & 0xF) != 0)
            return InvalidArgumentError("PicoHarp T2 overflow: low 4 time bits must be 0");
          return 0xF0000000u | f.time;
        default:
          return InvalidArgumentError(fmt::format("PicoHarp T2 has no {} records", RecordKindName(f.kind)));
      }
    case RecordLayout::kPicoHarpT3:
      switch (f.kind) {
        case RecordKind::kPhoton:
          if (f.channel < 1 || f.channel > kPicoHarpMaxChannel)
            return FieldTooLarge("channel", f.channel, kPicoHarpMaxChannel);
          if (f.dtime > 0xFFF) return FieldTooLarge("dtime", f.dtime, 0xFFF);
          return (std::uint32_t{f.channel} << 28) | (std::uint32_t{f.dtime} << 16) | f.time;
        case RecordKind::kMarker:
          if (f.markers == 0 || f.markers > 0xFFF) return FieldTooLarge("markers", f.markers, 0xFFF);
          return 0xF0000000u | (std::uint32_t{f.markers} << 16) | f.time;
        case RecordKind::kOverflow:
          return 0xF0000000u | f.time;
        default:
          return InvalidArgumentError(fmt::format("PicoHarp T3 has no {} records", RecordKindName(f.kind)));
      }
    case RecordLayout::kHydraHarpT2:
    case RecordLayout::kHydraHarpT3: {
      const bool t3 = layout == RecordLayout::kHydraHarpT3;
      if (f.dtime > (t3 ? 0x7FFFu : 0u)) return FieldTooLarge("dtime", f.dtime, t3 ? 0x7FFF : 0);
      const std::uint32_t dtime_bits = t3 ? std::uint32_t{f.dtime} << 10 : 0;
      switch (f.kind) {
        case RecordKind::kPhoton:
          if (f.channel > 0x3F) return FieldTooLarge("channel", f.channel, 0x3F);
          return (std::uint32_t{f.channel} << 25) | dtime_bits | f.time;
        case RecordKind::kMarker:
          if (f.markers == 0 || f.markers > 0xF) return FieldTooLarge("markers", f.markers, 0xF);
          return 0x80000000u | (std::uint32_t{f.markers} << 25) | dtime_bits | f.time;
        case RecordKind::kOverflow:
          return 0x80000000u | (0x3Fu << 25) | dtime_bits | f.time;
        case RecordKind::kSync:
          if (t3) return InvalidArgumentError("T3 records have no sync records");
          return 0x80000000u | f.time;
        default:
          return InvalidArgumentError("cannot encode an invalid record");
      }
    }
  }
  return InvalidArgumentError("unknown record layout");
}

}  // namespace umbra::tttr
