#include "core/tttr/record_format.h"

#include <fmt/format.h>
#include <array>

namespace umbra::tttr {
namespace {

// Wrap periods from apx_tttrrecords.html: PicoHarp T2 210698240, PicoHarp T3 65536, HydraHarp V1 T2
// 33552000, HydraHarp V2 / TimeHarp 260 / MultiHarp T2 33554432 (2^25), all HydraHarp-style T3 1024.
constexpr std::uint64_t kPicoHarpT2Wrap = 210698240;
constexpr std::uint64_t kPicoHarpT3Wrap = 65536;
constexpr std::uint64_t kHydraHarpV1T2Wrap = 33552000;
constexpr std::uint64_t kGenericT2Wrap = 33554432;
constexpr std::uint64_t kGenericT3Wrap = 1024;

using L = RecordLayout;
constexpr std::array<RecordFormat, 18> kFormats = {{
    {kPicoHarpT2, "PicoHarp 300 T2", L::kPicoHarpT2, kPicoHarpT2Wrap, false},
    {kPicoHarpT3, "PicoHarp 300 T3", L::kPicoHarpT3, kPicoHarpT3Wrap, false},
    {kHydraHarpV1T2, "HydraHarp V1 T2", L::kHydraHarpT2, kHydraHarpV1T2Wrap, false},
    {kHydraHarpV1T3, "HydraHarp V1 T3", L::kHydraHarpT3, kGenericT3Wrap, false},
    {kHydraHarpV2T2, "HydraHarp V2 T2", L::kHydraHarpT2, kGenericT2Wrap, true},
    {kHydraHarpV2T3, "HydraHarp V2 T3", L::kHydraHarpT3, kGenericT3Wrap, true},
    {kTimeHarp260NT2, "TimeHarp 260 N T2", L::kHydraHarpT2, kGenericT2Wrap, true},
    {kTimeHarp260NT3, "TimeHarp 260 N T3", L::kHydraHarpT3, kGenericT3Wrap, true},
    {kTimeHarp260PT2, "TimeHarp 260 P T2", L::kHydraHarpT2, kGenericT2Wrap, true},
    {kTimeHarp260PT3, "TimeHarp 260 P T3", L::kHydraHarpT3, kGenericT3Wrap, true},
    {kGenericT2, "Generic T2 (MultiHarp, PicoHarp 330)", L::kHydraHarpT2, kGenericT2Wrap, true},
    {kGenericT3, "Generic T3 (MultiHarp, PicoHarp 330)", L::kHydraHarpT3, kGenericT3Wrap, true},
    // An older edition of apx_tttrrecords.html lists the TimeHarp 260 codes with sub-ID 1, and the T2 table
    // lists $01010207; files written with these codes use the same layouts.
    {0x01010205, "TimeHarp 260 N T2", L::kHydraHarpT2, kGenericT2Wrap, true},
    {0x01010305, "TimeHarp 260 N T3", L::kHydraHarpT3, kGenericT3Wrap, true},
    {0x01010206, "TimeHarp 260 P T2", L::kHydraHarpT2, kGenericT2Wrap, true},
    {0x01010306, "TimeHarp 260 P T3", L::kHydraHarpT3, kGenericT3Wrap, true},
    {0x01010207, "Generic T2 (MultiHarp, PicoHarp 330)", L::kHydraHarpT2, kGenericT2Wrap, true},
    {0x01010307, "Generic T3 (MultiHarp, PicoHarp 330)", L::kHydraHarpT3, kGenericT3Wrap, true},
}};

}  // namespace

std::span<const RecordFormat> KnownRecordFormats() { return kFormats; }

std::optional<RecordFormat> FindRecordFormat(std::uint32_t code) {
  for (const RecordFormat& f : kFormats) {
    if (f.code == code) return f;
  }
  return std::nullopt;
}

std::string RecordTypeHex(std::uint32_t code) { return fmt::format("0x{:08x}", code); }

}  // namespace umbra::tttr
