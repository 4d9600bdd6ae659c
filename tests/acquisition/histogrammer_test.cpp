// Streaming histogrammers: T3 per channel and per scan point (markers, schedule, photon count), binning and
// window, chunked feeding; T2 differences to a start channel, start-stop and inter-arrival histograms.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numeric>
#include <random>

#include "acquisition/t2_histogrammer.h"
#include "acquisition/t3_histogrammer.h"
#include "tests/acquisition/ptu_test_util.h"

namespace umbra::acquisition {
namespace {

using testing::Encode;
using testing::Marker;
using testing::Photon;
using testing::Sync;

constexpr double kSync = 100e-9;  // 100 ns sync period
constexpr double kRes = 64e-12;   // 64 ps dtime

std::uint64_t Sum(std::span<const std::uint32_t> h) {
  return std::accumulate(h.begin(), h.end(), std::uint64_t{0});
}

// A T3 scan: `points` points, each started by marker bit 1, point p has p+1 photons on channel 1 at dtime
// 10p and 2 on channel 2 at dtime 100; marker bit 2 (a line marker) in between must not split points.
std::vector<tttr::Event> MarkerScan(int points) {
  std::vector<tttr::Event> ev;
  ev.push_back(Photon(1, 1, 5));  // before the first marker: belongs to no point
  std::uint64_t t = 10;
  for (int p = 0; p < points; ++p) {
    ev.push_back(Marker(t, 1));
    for (int k = 0; k <= p; ++k) ev.push_back(Photon(t += 700, 1, static_cast<std::uint16_t>(10 * p)));
    if (p % 3 == 0) ev.push_back(Marker(t += 1, 2));
    ev.push_back(Photon(t += 3000, 2, 100));
    ev.push_back(Photon(t += 3000, 2, 100));
  }
  return ev;
}

TEST(T3Histogrammer, MarkerDelimitedPointsPerChannel) {
  for (std::uint32_t code :
       {tttr::kHydraHarpV2T3, tttr::kHydraHarpV1T3, tttr::kPicoHarpT3, tttr::kGenericT3}) {
    const auto f = *tttr::FindRecordFormat(code);
    SCOPED_TRACE(f.name);
    const auto records = Encode(f, MarkerScan(20));
    T3HistogramOptions o;
    o.channels = {1, 2};
    o.bins = 256;
    o.points.delimiter = PointDelimiter::kMarker;
    o.points.marker_mask = 1;
    auto h = T3Histogrammer::Create(f, kSync, kRes, o);
    ASSERT_TRUE(h.ok()) << h.status().ToString();
    // Fed in uneven chunks; points finish as their successor's marker arrives.
    size_t i = 0;
    std::int64_t seen_finished = 0;
    for (size_t chunk : {1, 7, 50, 3, 1000000}) {
      const size_t n = std::min(chunk, records.size() - i);
      ASSERT_TRUE(h->Feed(std::span(records).subspan(i, n)).ok());
      i += n;
      EXPECT_GE(h->finished_points(), seen_finished);
      seen_finished = h->finished_points();
    }
    EXPECT_EQ(h->finished_points(), 19);  // the last point is open until the end of the stream
    h->Finish();
    ASSERT_EQ(h->finished_points(), 20);
    for (int p = 0; p < 20; ++p) {
      EXPECT_EQ(h->histogram(p, 0)[10 * p], static_cast<std::uint32_t>(p + 1)) << "point " << p;
      EXPECT_EQ(Sum(h->histogram(p, 0)), static_cast<std::uint64_t>(p + 1));
      EXPECT_EQ(h->histogram(p, 1)[100], 2u);
      EXPECT_EQ(Sum(h->histogram(p, 1)), 2u);
    }
    const HistogramSummary& s = h->summary();
    EXPECT_EQ(s.unassigned, 1u);
    EXPECT_EQ(s.counted, 210u + 40u);
    EXPECT_EQ(s.photons, 251u);
    EXPECT_EQ(s.markers, 20u + 7u);
  }
}

// The fast loop against a plain reference built on the event decoder, on random streams of every T3
// format with markers and overflows, for each way of delimiting points, fed in random chunk sizes.
TEST(T3Histogrammer, MatchesAReferenceOnRandomStreams) {
  for (std::uint32_t code :
       {tttr::kPicoHarpT3, tttr::kHydraHarpV1T3, tttr::kHydraHarpV2T3, tttr::kGenericT3}) {
    const auto f = *tttr::FindRecordFormat(code);
    std::mt19937_64 rng(code);
    std::vector<tttr::Event> ev;
    std::uint64_t t = 0;
    for (int i = 0; i < 20000; ++i) {
      t += (i % 500 == 0) ? f.wrap_period * (rng() % 40) : rng() % 700;
      if (rng() % 50 == 0) {
        ev.push_back(Marker(t, static_cast<std::uint16_t>(1 + rng() % 3)));
      } else {
        const int ch = f.layout == tttr::RecordLayout::kPicoHarpT3 ? 1 + static_cast<int>(rng() % 4)
                                                                   : static_cast<int>(rng() % 5);
        ev.push_back(Photon(t, ch, static_cast<std::uint16_t>(rng() % 700)));
      }
    }
    const auto records = Encode(f, ev);
    for (PointDelimiter d : {PointDelimiter::kNone, PointDelimiter::kMarker, PointDelimiter::kSchedule,
                             PointDelimiter::kPhotonCount}) {
      SCOPED_TRACE(std::string(f.name) + " " + PointDelimiterName(d));
      T3HistogramOptions o;
      o.bins = 50;
      o.bin_width_s = 3 * kRes;
      o.window_start_s = 20 * kRes;
      o.channels = {1, 3};
      o.points.delimiter = d;
      o.points.marker_mask = 2;
      o.points.dwell_s = 30e-6;
      o.points.photons_per_point = 97;
      auto h = T3Histogrammer::Create(f, kSync, kRes, o);
      ASSERT_TRUE(h.ok());
      for (size_t at = 0; at < records.size();) {
        const size_t n = std::min<size_t>(records.size() - at, 1 + rng() % 3000);
        ASSERT_TRUE(h->Feed(std::span(records).subspan(at, n)).ok());
        at += n;
      }
      h->Finish();
      // Reference: decode events, assign points, bin.
      std::map<std::pair<std::int64_t, int>, std::vector<std::uint32_t>> ref;
      std::int64_t point = d == PointDelimiter::kMarker ? -1 : 0;
      std::uint64_t in_point = 0;
      tttr::EventDecoder dec(f);
      dec.Decode(records, [&](const tttr::Event& e) {
        if (e.kind == tttr::RecordKind::kMarker && d == PointDelimiter::kMarker && (e.markers & 2)) ++point;
        if (e.kind != tttr::RecordKind::kPhoton) return;
        if (d == PointDelimiter::kSchedule)
          point = static_cast<std::int64_t>(std::floor(e.time * kSync / 30e-6 + 1e-9));
        if (d == PointDelimiter::kPhotonCount) point = static_cast<std::int64_t>(in_point++ / 97);
        const int slot = e.channel == 1 ? 0 : e.channel == 3 ? 1 : -1;
        const double x = std::floor((e.dtime * kRes - 20 * kRes) / (3 * kRes) + 1e-9);
        if (point < 0 || slot < 0 || x < 0 || x >= 50) return;
        auto& hist = ref[{point, slot}];
        hist.resize(50);
        ++hist[static_cast<size_t>(x)];
      });
      std::uint64_t total = 0;
      for (std::int64_t p = 0; p < h->finished_points(); ++p) {
        for (int slot = 0; slot < 2; ++slot) {
          const auto got = h->histogram(p, slot);
          std::vector<std::uint32_t> want =
              ref.count({p, slot}) ? ref[{p, slot}] : std::vector<std::uint32_t>(50);
          ASSERT_EQ(std::vector<std::uint32_t>(got.begin(), got.end()), want)
              << "point " << p << " slot " << slot;
          total += Sum(got);
        }
      }
      std::uint64_t ref_total = 0;
      for (const auto& [key, hist] : ref) ref_total += Sum(hist);
      EXPECT_EQ(total, ref_total);
      EXPECT_EQ(h->summary().counted, total);
      EXPECT_EQ(h->summary().overflows, dec.overflows());
      EXPECT_GT(total, 1000u);
    }
  }
}

TEST(T3Histogrammer, MaxPointsAndSummedChannels) {
  const auto f = *tttr::FindRecordFormat(tttr::kHydraHarpV2T3);
  const auto records = Encode(f, MarkerScan(10));
  T3HistogramOptions o;
  o.bins = 128;
  o.points.delimiter = PointDelimiter::kMarker;
  o.points.max_points = 4;
  auto h = T3Histogrammer::Create(f, kSync, kRes, o);
  ASSERT_TRUE(h->Feed(records).ok());
  h->Finish();
  EXPECT_EQ(h->finished_points(), 4);
  EXPECT_EQ(h->num_slots(), 1);
  EXPECT_EQ(Sum(h->histogram(3, 0)), 4u + 2u);  // both channels summed
  EXPECT_EQ(h->histogram(3, 0)[30], 4u);
  EXPECT_EQ(h->histogram(3, 0)[100], 2u);
  EXPECT_EQ(h->summary().unassigned, 1u + 6 * 2 + (5 + 6 + 7 + 8 + 9 + 10));
}

TEST(T3Histogrammer, TimeScheduleAcrossOverflows) {
  // Points of 1 ms = 10000 sync periods; photons every 1000 syncs: 10 per point, across many wraps.
  const auto f = *tttr::FindRecordFormat(tttr::kHydraHarpV2T3);
  std::vector<tttr::Event> ev;
  for (int k = 0; k < 100; ++k) ev.push_back(Photon(500 + 1000ull * k, 1, static_cast<std::uint16_t>(k % 7)));
  const auto records = Encode(f, ev);
  T3HistogramOptions o;
  o.bins = 8;
  o.points.delimiter = PointDelimiter::kSchedule;
  o.points.dwell_s = 1e-3;
  auto h = T3Histogrammer::Create(f, kSync, kRes, o);
  for (std::uint32_t r : records) ASSERT_TRUE(h->Feed(std::span(&r, 1)).ok());
  h->Finish();
  ASSERT_EQ(h->finished_points(), 10);
  for (int p = 0; p < 10; ++p) EXPECT_EQ(Sum(h->histogram(p, 0)), 10u) << p;
  // A later start skips the first 2.5 points' photons; a gap leaves empty points.
  o.points.start_s = 2.5e-3;
  auto late = T3Histogrammer::Create(f, kSync, kRes, o);
  ASSERT_TRUE(late->Feed(records).ok());
  late->Finish();
  EXPECT_EQ(late->summary().unassigned, 25u);
  EXPECT_EQ(Sum(late->histogram(0, 0)), 10u);
}

TEST(T3Histogrammer, PhotonCountPoints) {
  const auto f = *tttr::FindRecordFormat(tttr::kPicoHarpT3);
  std::vector<tttr::Event> ev;
  for (int k = 0; k < 95; ++k) ev.push_back(Photon(100ull * k, 1 + k % 4, 3));
  T3HistogramOptions o;
  o.bins = 4;
  o.points.delimiter = PointDelimiter::kPhotonCount;
  o.points.photons_per_point = 10;
  auto h = T3Histogrammer::Create(f, kSync, kRes, o);
  ASSERT_TRUE(h->Feed(Encode(f, ev)).ok());
  EXPECT_EQ(h->finished_points(), 9);
  h->Finish();
  EXPECT_EQ(h->finished_points(), 10);
  EXPECT_EQ(h->histogram(8, 0)[3], 10u);
  EXPECT_EQ(h->histogram(9, 0)[3], 5u);
}

TEST(T3Histogrammer, BinningAndWindow) {
  const auto f = *tttr::FindRecordFormat(tttr::kHydraHarpV2T3);
  std::vector<tttr::Event> ev;
  for (int d = 0; d < 1000; ++d)
    ev.push_back(Photon(static_cast<std::uint64_t>(d), 3, static_cast<std::uint16_t>(d)));
  T3HistogramOptions o;
  o.bins = 10;
  o.bin_width_s = 5 * kRes;       // 5 dtime values per bin
  o.window_start_s = 100 * kRes;  // starts at dtime 100
  auto h = T3Histogrammer::Create(f, kSync, kRes, o);
  ASSERT_TRUE(h->Feed(Encode(f, ev)).ok());
  h->Finish();
  for (int b = 0; b < 10; ++b) EXPECT_EQ(h->histogram(0, 0)[b], 5u) << b;
  EXPECT_EQ(h->summary().counted, 50u);
  EXPECT_EQ(h->summary().out_of_window, 950u);
  // Unlisted channels are counted apart.
  o.channels = {1};
  auto other = T3Histogrammer::Create(f, kSync, kRes, o);
  ASSERT_TRUE(other->Feed(Encode(f, ev)).ok());
  EXPECT_EQ(other->summary().other_channels, 1000u);
}

TEST(T3Histogrammer, InvalidRecordStopsWithItsIndex) {
  const auto f = *tttr::FindRecordFormat(tttr::kPicoHarpT3);
  std::vector<std::uint32_t> r = {0x10010001u, 0x10010002u, 0x00010003u /* channel 0 */, 0x10010004u};
  auto h = T3Histogrammer::Create(f, kSync, kRes, {});
  ASSERT_TRUE(h->Feed(std::span(r).subspan(0, 1)).ok());
  const Status s = h->Feed(std::span(r).subspan(1));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(h->failed_record(), 2u);
  EXPECT_NE(s.message().find("record 2: 0x00010003"), std::string::npos) << s.message();
}

TEST(T3Histogrammer, StorageIsBounded) {
  const auto f = *tttr::FindRecordFormat(tttr::kHydraHarpV2T3);
  T3HistogramOptions o;
  o.points.delimiter = PointDelimiter::kSchedule;
  o.points.dwell_s = 1e-9;  // a new point every 10th of a sync period
  o.points.max_storage_bytes = 1 << 20;
  auto h = T3Histogrammer::Create(f, kSync, kRes, o);
  const auto records = Encode(f, {Photon(1u << 30, 1, 1)});
  const Status s = h->Feed(records);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("storage would exceed"), std::string::npos);
}

TEST(T3Histogrammer, OptionsAreValidated) {
  const auto f = *tttr::FindRecordFormat(tttr::kHydraHarpV2T3);
  T3HistogramOptions o;
  o.channels = {64};
  EXPECT_FALSE(T3Histogrammer::Create(f, kSync, kRes, o).ok());
  o = {};
  o.points.delimiter = PointDelimiter::kSchedule;
  EXPECT_FALSE(T3Histogrammer::Create(f, kSync, kRes, o).ok());
  EXPECT_FALSE(T3Histogrammer::Create(*tttr::FindRecordFormat(tttr::kHydraHarpV2T2), kSync, kRes, {}).ok());
}

// T2: photons at known delays after syncs (HydraHarp T2: sync = channel 0).
TEST(T2Histogrammer, SinceStartStartStopAndInterArrival) {
  const auto f = *tttr::FindRecordFormat(tttr::kHydraHarpV2T2);
  std::vector<tttr::Event> ev;
  std::uint64_t t = 0;
  for (int k = 0; k < 200; ++k) {
    t += 50000000;  // 50 us between syncs at 1 ps units: crosses the 2^25 wrap every time
    ev.push_back(Sync(t));
    ev.push_back(Photon(t + 1000 + k % 3 * 20, 1));  // 1000..1040 ps
    ev.push_back(Photon(t + 2500, 1));               // a second photon on channel 1 in the same period
    ev.push_back(Photon(t + 7000, 2));
  }
  const auto records = Encode(f, ev);
  T2HistogramOptions o;
  o.bins = 100;
  o.bin_width_s = 100e-12;
  auto since = T2Histogrammer::Create(f, 1e-12, o);
  ASSERT_TRUE(since.ok()) << since.status().ToString();
  ASSERT_TRUE(since->Feed(records).ok());
  EXPECT_EQ(since->histogram(1)[10], 200u);  // 1000..1002 ps -> bin 10
  EXPECT_EQ(since->histogram(1)[25], 200u);
  EXPECT_EQ(since->histogram(2)[70], 200u);
  EXPECT_TRUE(since->histogram(0).empty());  // the start channel has no histogram
  EXPECT_EQ(since->summary().counted, 600u);
  EXPECT_EQ(since->summary().overflows, (200ull * 50000000 + 7000) / 33554432);  // wraps, not records
  EXPECT_LT(records.size() - ev.size(), since->summary().overflows);

  o.mode = T2HistogramMode::kStartStop;
  auto ss = T2Histogrammer::Create(f, 1e-12, o);
  ASSERT_TRUE(ss->Feed(records).ok());
  EXPECT_EQ(ss->histogram(1)[10], 200u);
  EXPECT_EQ(ss->histogram(1)[25], 0u);  // only the first stop after each start

  o.mode = T2HistogramMode::kInterArrival;
  o.stop_channels = {1};
  o.bin_width_s = 500e-12;
  auto ia = T2Histogrammer::Create(f, 1e-12, o);
  ASSERT_TRUE(ia->Feed(records).ok());
  EXPECT_EQ(ia->histogram(1)[2] + ia->histogram(1)[2 + 1],
            200u);  // 1460..1500 ps after the first of the pair
  EXPECT_EQ(ia->summary().counted, 200u);
  EXPECT_EQ(ia->summary().out_of_window, 199u);  // ~50 us to the next period's photon
}

TEST(T2Histogrammer, PicoHarpChannelZeroAsStart) {
  const auto f = *tttr::FindRecordFormat(tttr::kPicoHarpT2);
  std::vector<tttr::Event> ev;
  for (int k = 0; k < 50; ++k) {
    ev.push_back(Photon(300000000ull * k, 0));
    ev.push_back(Photon(300000000ull * k + 40, 1));
  }
  T2HistogramOptions o;
  o.bins = 16;
  auto h = T2Histogrammer::Create(f, 4e-12, o);
  ASSERT_TRUE(h->Feed(Encode(f, ev)).ok());
  EXPECT_EQ(h->histogram(1)[40 < 16 ? 40 : 0], 0u);
  EXPECT_EQ(h->summary().out_of_window, 50u);  // 40 units > 16 bins of 1 unit
  o.bins = 64;
  auto wide = T2Histogrammer::Create(f, 4e-12, o);
  ASSERT_TRUE(wide->Feed(Encode(f, ev)).ok());
  EXPECT_EQ(wide->histogram(1)[40], 50u);
}

// T2 scan points on a time schedule: the dwell boundaries are true times from the timetags.
TEST(T2Histogrammer, DwellPointsSplitAtTrueTimes) {
  const auto f = *tttr::FindRecordFormat(tttr::kHydraHarpV2T2);
  std::vector<tttr::Event> ev;
  for (int k = 0; k < 30; ++k) {  // a sync every 10 us, a photon 100 ps later
    const std::uint64_t t = 10000000ull * k;
    ev.push_back(Sync(t));
    ev.push_back(Photon(t + 100, 1));
  }
  T2HistogramOptions o;
  o.bins = 10;
  o.bin_width_s = 50e-12;
  o.points.delimiter = PointDelimiter::kSchedule;
  o.points.dwell_s = 100e-6;  // 10 periods per point
  o.points.max_points = 2;
  auto h = T2Histogrammer::Create(f, 1e-12, o);
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  ASSERT_TRUE(h->Feed(Encode(f, ev)).ok());
  EXPECT_EQ(h->points(), 2);
  EXPECT_EQ(h->histogram(0, 1)[2], 10u);
  EXPECT_EQ(h->histogram(1, 1)[2], 10u);
  EXPECT_TRUE(h->histogram(2, 1).empty());
  EXPECT_EQ(h->summary().unassigned, 10u);  // the third 100 us: past max_points
}

}  // namespace
}  // namespace umbra::acquisition
