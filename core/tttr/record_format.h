// PicoQuant TTTR record types (TTResultFormat_TTTRRecType): which bit layout a 32-bit record has, its
// overflow (wrap) period and how overflow records count. Source: PicoQuant's public "Time-Tagged File
// Format Demos" (doc/apx_tttrrecords.html, PTU/C/ptudemo.cc).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "core/status.h"

namespace umbra::tttr {

// The four bit layouts every known record type uses (bits listed from the MSB).
enum class RecordLayout {
  kPicoHarpT2,   // channel:4 timetag:28; channel 15 = special (timetag & 0xF: 0 overflow, else markers)
  kPicoHarpT3,   // channel:4 dtime:12 nsync:16; channel 15 = special (dtime: 0 overflow, else markers)
  kHydraHarpT2,  // special:1 channel:6 timetag:25; special: 63 overflow, 0 sync, 1..15 markers
  kHydraHarpT3,  // special:1 channel:6 dtime:15 nsync:10; special: 63 overflow, 1..15 markers
};

struct RecordFormat {
  std::uint32_t code = 0;  // TTResultFormat_TTTRRecType, e.g. 0x01010304
  const char* name = "";   // e.g. "HydraHarp V2 T3"
  RecordLayout layout = RecordLayout::kHydraHarpT3;
  // Time units per overflow record (timetag units for T2, sync periods for T3).
  std::uint64_t wrap_period = 0;
  // True when an overflow record carries its count in the time field (0 still means one overflow);
  // false for the formats where every overflow record is exactly one wrap (PicoHarp, HydraHarp V1).
  bool counted_overflows = false;

  bool is_t3() const { return layout == RecordLayout::kPicoHarpT3 || layout == RecordLayout::kHydraHarpT3; }
};

// Named record type codes.
inline constexpr std::uint32_t kPicoHarpT2 = 0x00010203;
inline constexpr std::uint32_t kPicoHarpT3 = 0x00010303;
inline constexpr std::uint32_t kHydraHarpV1T2 = 0x00010204;
inline constexpr std::uint32_t kHydraHarpV1T3 = 0x00010304;
inline constexpr std::uint32_t kHydraHarpV2T2 = 0x01010204;
inline constexpr std::uint32_t kHydraHarpV2T3 = 0x01010304;
inline constexpr std::uint32_t kTimeHarp260NT2 = 0x00010205;
inline constexpr std::uint32_t kTimeHarp260NT3 = 0x00010305;
inline constexpr std::uint32_t kTimeHarp260PT2 = 0x00010206;
inline constexpr std::uint32_t kTimeHarp260PT3 = 0x00010306;
inline constexpr std::uint32_t kGenericT2 = 0x00010207;  // MultiHarp 150/160, PicoHarp 330
inline constexpr std::uint32_t kGenericT3 = 0x00010307;

// Every record type this build decodes, in a fixed order.
std::span<const RecordFormat> KnownRecordFormats();
// The format of `code`, or nullopt for an unknown record type.
std::optional<RecordFormat> FindRecordFormat(std::uint32_t code);
// "0x01010304".
std::string RecordTypeHex(std::uint32_t code);

}  // namespace umbra::tttr
