// core/tttr: record layouts, overflow counting, and round trips of every record type.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "core/tttr/event_codec.h"
#include "core/tttr/record_codec.h"
#include "core/tttr/record_format.h"

namespace umbra::tttr {
namespace {

TEST(RecordFormat, KnownTypesAndWrapPeriods) {
  EXPECT_EQ(FindRecordFormat(kPicoHarpT2)->wrap_period, 210698240u);
  EXPECT_EQ(FindRecordFormat(kPicoHarpT3)->wrap_period, 65536u);
  // HydraHarp V1 and V2 T2 wrap at different periods.
  EXPECT_EQ(FindRecordFormat(kHydraHarpV1T2)->wrap_period, 33552000u);
  EXPECT_EQ(FindRecordFormat(kHydraHarpV2T2)->wrap_period, 33554432u);
  EXPECT_FALSE(FindRecordFormat(kHydraHarpV1T2)->counted_overflows);
  EXPECT_TRUE(FindRecordFormat(kHydraHarpV2T2)->counted_overflows);
  for (std::uint32_t code : {kHydraHarpV1T3, kHydraHarpV2T3, kTimeHarp260NT3, kTimeHarp260PT3, kGenericT3}) {
    ASSERT_TRUE(FindRecordFormat(code)) << RecordTypeHex(code);
    EXPECT_EQ(FindRecordFormat(code)->wrap_period, 1024u);
    EXPECT_TRUE(FindRecordFormat(code)->is_t3());
  }
  for (std::uint32_t code : {kTimeHarp260NT2, kTimeHarp260PT2, kGenericT2}) {
    EXPECT_EQ(FindRecordFormat(code)->layout, RecordLayout::kHydraHarpT2);
    EXPECT_EQ(FindRecordFormat(code)->wrap_period, 33554432u);
  }
  EXPECT_FALSE(FindRecordFormat(0x00010208 + 0x1000000 * 7));
  EXPECT_FALSE(FindRecordFormat(0));
  EXPECT_EQ(RecordTypeHex(kHydraHarpV2T3), "0x01010304");
}

TEST(RecordCodec, KnownBitPatterns) {
  // HydraHarp T3 photon: channel 1, dtime 382, nsync 545.
  const std::uint32_t r = (1u << 25) | (382u << 10) | 545u;
  RawRecord d = DecodeRecord(RecordLayout::kHydraHarpT3, r);
  EXPECT_EQ(d.kind, RecordKind::kPhoton);
  EXPECT_EQ(d.channel, 1);
  EXPECT_EQ(d.dtime, 382);
  EXPECT_EQ(d.time, 545u);
  // HydraHarp T3 overflow with count 3; marker 0b0101.
  d = DecodeRecord(RecordLayout::kHydraHarpT3, 0xFE000003u);
  EXPECT_EQ(d.kind, RecordKind::kOverflow);
  EXPECT_EQ(OverflowCount(*FindRecordFormat(kHydraHarpV2T3), d), 3u);
  EXPECT_EQ(OverflowCount(*FindRecordFormat(kHydraHarpV1T3), d), 1u);  // V1: always one
  d = DecodeRecord(RecordLayout::kHydraHarpT3, 0xFE000000u);
  EXPECT_EQ(OverflowCount(*FindRecordFormat(kHydraHarpV2T3), d), 1u);  // 0: old-style single overflow
  d = DecodeRecord(RecordLayout::kHydraHarpT3, 0x80000000u | (5u << 25) | 17u);
  EXPECT_EQ(d.kind, RecordKind::kMarker);
  EXPECT_EQ(d.markers, 5);
  // HydraHarp T2: sync (special, channel 0), T3 has none.
  EXPECT_EQ(DecodeRecord(RecordLayout::kHydraHarpT2, 0x80000123u).kind, RecordKind::kSync);
  EXPECT_EQ(DecodeRecord(RecordLayout::kHydraHarpT3, 0x80000123u).kind, RecordKind::kInvalid);
  EXPECT_EQ(DecodeRecord(RecordLayout::kHydraHarpT2, 0x80000000u | (20u << 25)).kind, RecordKind::kInvalid);
  // PicoHarp T2: channel 15 + low nibble 0 = overflow, else markers; channels 5..14 are garbage.
  EXPECT_EQ(DecodeRecord(RecordLayout::kPicoHarpT2, 0xF0000010u).kind, RecordKind::kOverflow);
  d = DecodeRecord(RecordLayout::kPicoHarpT2, 0xF0000012u);
  EXPECT_EQ(d.kind, RecordKind::kMarker);
  EXPECT_EQ(d.markers, 2);
  EXPECT_EQ(DecodeRecord(RecordLayout::kPicoHarpT2, 0x70000000u).kind, RecordKind::kInvalid);
  d = DecodeRecord(RecordLayout::kPicoHarpT2, 0x1000ABCDu);
  EXPECT_EQ(d.kind, RecordKind::kPhoton);
  EXPECT_EQ(d.channel, 1);
  EXPECT_EQ(d.time, 0xABCDu);
  // PicoHarp T3: channel 0 is not defined, dtime 0 on channel 15 = overflow.
  EXPECT_EQ(DecodeRecord(RecordLayout::kPicoHarpT3, 0x00010005u).kind, RecordKind::kInvalid);
  EXPECT_EQ(DecodeRecord(RecordLayout::kPicoHarpT3, 0xF0001234u).kind, RecordKind::kOverflow);
  d = DecodeRecord(RecordLayout::kPicoHarpT3, 0x2ABC1234u);
  EXPECT_EQ(d.kind, RecordKind::kPhoton);
  EXPECT_EQ(d.channel, 2);
  EXPECT_EQ(d.dtime, 0xABC);
  EXPECT_EQ(d.time, 0x1234u);
}

// Every valid 32-bit pattern decodes and encodes back to itself, for every layout.
TEST(RecordCodec, RawRoundTripOfRandomRecords) {
  std::mt19937 rng(7);
  for (RecordLayout layout : {RecordLayout::kPicoHarpT2, RecordLayout::kPicoHarpT3,
                              RecordLayout::kHydraHarpT2, RecordLayout::kHydraHarpT3}) {
    int valid = 0, invalid = 0;
    for (int i = 0; i < 200000; ++i) {
      std::uint32_t r = rng();
      if (i % 4 == 0) r |= 0xF0000000u;  // plenty of special records
      if (layout == RecordLayout::kHydraHarpT2 && i % 8 == 1) r = 0x80000000u | (r & 0x1FFFFFFu);  // syncs
      const RawRecord d = DecodeRecord(layout, r);
      if (d.kind == RecordKind::kInvalid) {
        ++invalid;
        continue;
      }
      ++valid;
      const auto e = EncodeRecord(layout, d);
      ASSERT_TRUE(e.ok()) << e.status().ToString();
      ASSERT_EQ(*e, r) << "layout " << static_cast<int>(layout) << " kind " << RecordKindName(d.kind);
    }
    EXPECT_GT(valid, 1000);
    if (layout != RecordLayout::kHydraHarpT2) {
      EXPECT_GT(invalid, 0);
    }
  }
}

TEST(RecordCodec, EncodeRejectsFieldsThatDoNotFit) {
  RawRecord r;
  r.kind = RecordKind::kPhoton;
  r.channel = 1;
  r.time = 1024;  // nsync field is 10 bits
  EXPECT_FALSE(EncodeRecord(RecordLayout::kHydraHarpT3, r).ok());
  r.time = 5;
  r.dtime = 0x8000;
  EXPECT_FALSE(EncodeRecord(RecordLayout::kHydraHarpT3, r).ok());
  r.dtime = 0;
  r.channel = 0;
  EXPECT_FALSE(EncodeRecord(RecordLayout::kPicoHarpT3, r).ok());
  r.kind = RecordKind::kSync;
  EXPECT_FALSE(EncodeRecord(RecordLayout::kHydraHarpT3, r).ok());
  EXPECT_FALSE(EncodeRecord(RecordLayout::kPicoHarpT2, r).ok());
}

// A stream of events with long gaps (several wraps), markers and syncs, for a format.
std::vector<Event> SampleEvents(const RecordFormat& f, std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Event> events;
  std::uint64_t t = 0;
  const bool t3 = f.is_t3();
  for (int i = 0; i < 3000; ++i) {
    const std::uint64_t gap = (i % 97 == 0) ? f.wrap_period * (1 + rng() % 5000) + rng() % f.wrap_period
                                            : rng() % (f.wrap_period / 3);
    t += gap;
    Event e;
    e.time = t;
    const int what = static_cast<int>(rng() % 10);
    if (what == 0) {
      e.kind = RecordKind::kMarker;
      e.markers = static_cast<std::uint16_t>(1 + rng() % 15);
      if (f.layout == RecordLayout::kPicoHarpT2) {
        e.time = (t & ~std::uint64_t{0xF}) | e.markers;  // PicoHarp T2 markers live in the low time bits
        t = std::max(t, e.time);
      }
    } else if (what == 1 && f.layout == RecordLayout::kHydraHarpT2) {
      e.kind = RecordKind::kSync;
      e.channel = 0;
    } else {
      e.kind = RecordKind::kPhoton;
      if (f.layout == RecordLayout::kPicoHarpT2) e.channel = static_cast<int>(rng() % 5);
      if (f.layout == RecordLayout::kPicoHarpT3) e.channel = static_cast<int>(1 + rng() % 4);
      if (f.layout == RecordLayout::kHydraHarpT2) e.channel = static_cast<int>(1 + rng() % 64);
      if (f.layout == RecordLayout::kHydraHarpT3) e.channel = static_cast<int>(rng() % 64);
      if (t3) e.dtime = static_cast<std::uint16_t>(rng() % (MaxDtime(f.layout) + 1));
    }
    events.push_back(e);
  }
  return events;
}

// encode(events) -> records -> decode == events (overflow events aside), for every known record type;
// and the overflow records' counts add up to the last event's wrap count.
TEST(EventCodec, RoundTripEveryRecordTypeWithOverflowsAndMarkers) {
  for (const RecordFormat& f : KnownRecordFormats()) {
    SCOPED_TRACE(f.name + std::string(" ") + RecordTypeHex(f.code));
    const std::vector<Event> events = SampleEvents(f, f.code);
    EventEncoder enc(f);
    std::vector<std::uint32_t> records;
    for (const Event& e : events) ASSERT_TRUE(enc.Append(e, &records).ok());
    EventDecoder dec(f);
    std::vector<Event> back;
    size_t overflow_records = 0, markers = 0;
    ASSERT_EQ(dec.Decode(records,
                         [&](const Event& e) {
                           if (e.kind == RecordKind::kOverflow) {
                             ++overflow_records;
                             return;
                           }
                           markers += e.kind == RecordKind::kMarker;
                           back.push_back(e);
                         }),
              records.size());
    ASSERT_EQ(back.size(), events.size());
    for (size_t i = 0; i < events.size(); ++i) ASSERT_EQ(back[i], events[i]) << "event " << i;
    EXPECT_GT(markers, 100u);
    EXPECT_EQ(dec.overflows(), enc.overflows());
    EXPECT_EQ(dec.overflows(), events.back().time / f.wrap_period);
    // Counted formats need far fewer overflow records than wraps.
    if (f.counted_overflows) {
      EXPECT_LT(overflow_records * 10, dec.overflows());
    } else {
      EXPECT_EQ(overflow_records, dec.overflows());
    }
    // Decoding in arbitrary chunks gives the same events.
    EventDecoder chunked(f);
    std::vector<Event> again;
    for (size_t i = 0; i < records.size(); i += 777) {
      const size_t n = std::min<size_t>(777, records.size() - i);
      chunked.Decode(std::span<const std::uint32_t>(records.data() + i, n), [&](const Event& e) {
        if (e.kind != RecordKind::kOverflow) again.push_back(e);
      });
    }
    EXPECT_EQ(again, back);
  }
}

TEST(EventCodec, CountedOverflowsAndChannelNumbering) {
  const RecordFormat hh2 = *FindRecordFormat(kHydraHarpV2T2);
  // Overflow count 5, then a photon on channel field 2 (demo channel 3) at timetag 10.
  const std::vector<std::uint32_t> records = {0xFE000005u, (2u << 25) | 10u, 0x80000000u | 7u};
  std::vector<Event> ev;
  EventDecoder dec(hh2);
  dec.Decode(records, [&](const Event& e) { ev.push_back(e); });
  ASSERT_EQ(ev.size(), 3u);
  EXPECT_EQ(ev[0].overflows, 5u);
  EXPECT_EQ(ev[1].channel, 3);
  EXPECT_EQ(ev[1].time, 5u * 33554432u + 10u);
  EXPECT_EQ(ev[2].kind, RecordKind::kSync);
  EXPECT_EQ(ev[2].channel, 0);
  // The same bits as HydraHarp V1: one overflow of 33552000.
  EventDecoder v1(*FindRecordFormat(kHydraHarpV1T2));
  ev.clear();
  v1.Decode(records, [&](const Event& e) { ev.push_back(e); });
  EXPECT_EQ(ev[1].time, 33552000u + 10u);
  // Invalid records stop the decoder at their index.
  EventDecoder ph(*FindRecordFormat(kPicoHarpT3));
  const std::vector<std::uint32_t> bad = {0x10000001u, 0x00000002u, 0x10000003u};
  EXPECT_EQ(ph.Decode(bad, [](const Event&) {}), 1u);
}

TEST(EventCodec, EncoderRejectsEventsBeforeTheCurrentPeriod) {
  const RecordFormat f = *FindRecordFormat(kHydraHarpV2T3);
  EventEncoder enc(f);
  std::vector<std::uint32_t> out;
  Event e;
  e.channel = 1;
  e.time = 5000;
  ASSERT_TRUE(enc.Append(e, &out).ok());
  e.time = 100;
  EXPECT_FALSE(enc.Append(e, &out).ok());
}

}  // namespace
}  // namespace umbra::tttr
