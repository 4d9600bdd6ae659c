// One 32-bit TTTR record <-> its fields, for each bit layout (apx_tttrrecords.html). Pure functions, no
// state: unwrapping overflows is event_codec.h's job. Records are little-endian uint32 in files.
#pragma once

#include <cstdint>

#include "core/status.h"
#include "core/tttr/record_format.h"

namespace umbra::tttr {

enum class RecordKind : std::uint8_t {
  kPhoton,    // an event on an input (detector) channel
  kSync,      // a sync event (HydraHarp-style T2 only: special bit with channel 0)
  kMarker,    // external marker bits
  kOverflow,  // the time field wrapped (once, or `count` times for the counted formats)
  kInvalid,   // a bit pattern the format does not define (garbage)
};

const char* RecordKindName(RecordKind kind);

// The fields of one record as stored. `time` is the raw timetag (T2) or nsync (T3) field; for markers
// of the PicoHarp T2 layout its low 4 bits are the marker bits, as the hardware writes them.
struct RawRecord {
  RecordKind kind = RecordKind::kInvalid;
  std::uint8_t channel = 0;   // channel field as stored (photons)
  std::uint16_t markers = 0;  // marker bits (markers)
  std::uint16_t dtime = 0;    // T3 only (HydraHarp T3 special records keep whatever the field holds)
  std::uint32_t time = 0;     // timetag / nsync field (overflows: the count field where counted)
  bool operator==(const RawRecord&) const = default;
};

// Highest input channel number (field value) a layout defines for photons: PicoHarp has 4 routed inputs
// (channels 0..4 in T2, 1..4 in T3), the HydraHarp layout a 6-bit field.
inline constexpr int kPicoHarpMaxChannel = 4;

// The HydraHarp layouts (T2 and T3) share their record kinds: bit 31 clear, a photon on the 6-bit channel
// field (bits 25..30); set, a special record: channel 0x3F an overflow, 1..15 markers, 0 the sync (T2 only).
inline void ClassifyHydraHarpRecord(std::uint32_t r, bool t2, RawRecord* out) {
  const auto channel = static_cast<std::uint8_t>((r >> 25) & 0x3Fu);
  if ((r >> 31) == 0) {
    out->kind = RecordKind::kPhoton;
    out->channel = channel;
  } else if (channel == 0x3F) {
    out->kind = RecordKind::kOverflow;
  } else if (t2 && channel == 0) {
    out->kind = RecordKind::kSync;
  } else if (channel >= 1 && channel <= 15) {
    out->kind = RecordKind::kMarker;
    out->markers = channel;
  } else {
    out->kind = RecordKind::kInvalid;
    out->channel = channel;
  }
}

inline RawRecord DecodeRecord(RecordLayout layout, std::uint32_t r) {
  RawRecord out;
  switch (layout) {
    case RecordLayout::kPicoHarpT2: {
      out.channel = static_cast<std::uint8_t>(r >> 28);
      out.time = r & 0x0FFFFFFFu;
      if (out.channel == 0xF) {
        out.channel = 0;
        out.markers = static_cast<std::uint16_t>(out.time & 0xF);
        out.kind = out.markers == 0 ? RecordKind::kOverflow : RecordKind::kMarker;
      } else {
        out.kind = out.channel <= kPicoHarpMaxChannel ? RecordKind::kPhoton : RecordKind::kInvalid;
      }
      return out;
    }
    case RecordLayout::kPicoHarpT3: {
      out.channel = static_cast<std::uint8_t>(r >> 28);
      out.time = r & 0xFFFFu;
      const auto dtime = static_cast<std::uint16_t>((r >> 16) & 0xFFFu);
      if (out.channel == 0xF) {
        out.channel = 0;
        out.markers = dtime;
        out.kind = dtime == 0 ? RecordKind::kOverflow : RecordKind::kMarker;
      } else {
        out.dtime = dtime;
        out.kind = (out.channel >= 1 && out.channel <= kPicoHarpMaxChannel) ? RecordKind::kPhoton
                                                                            : RecordKind::kInvalid;
      }
      return out;
    }
    case RecordLayout::kHydraHarpT2:
      out.time = r & 0x1FFFFFFu;
      ClassifyHydraHarpRecord(r, /*t2=*/true, &out);
      return out;
    case RecordLayout::kHydraHarpT3:
      out.time = r & 0x3FFu;
      out.dtime = static_cast<std::uint16_t>((r >> 10) & 0x7FFFu);  // kept for special records too
      ClassifyHydraHarpRecord(r, /*t2=*/false, &out);
      return out;
  }
  return out;
}

// The record for `fields`; an error names the field that does not fit the layout.
Result<std::uint32_t> EncodeRecord(RecordLayout layout, const RawRecord& fields);

// Number of wrap periods an overflow record stands for (apx_tttrrecords.html: one for PicoHarp and
// HydraHarp V1; otherwise the time field, where 0 is an old-style single overflow).
inline std::uint64_t OverflowCount(const RecordFormat& format, const RawRecord& record) {
  if (!format.counted_overflows || record.time == 0) return 1;
  return record.time;
}

// Largest count one overflow record can carry.
std::uint32_t MaxOverflowCount(const RecordFormat& format);
// Largest timetag / nsync field value of a layout.
std::uint32_t MaxTimeField(RecordLayout layout);
// Largest dtime field value of a T3 layout (0 for T2).
std::uint32_t MaxDtime(RecordLayout layout);

}  // namespace umbra::tttr
