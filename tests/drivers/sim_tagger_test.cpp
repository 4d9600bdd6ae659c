// The simulated tagger with the simulated galvo on a shared bench and a manual clock.
#include "drivers/sim/sim_tagger.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/tttr/event_codec.h"
#include "core/units.h"
#include "drivers/registry.h"
#include "drivers/sim/sim_galvo.h"
#include "tests/support/test_support.h"

namespace umbra::drivers {
namespace {

struct Scan {
  std::vector<uint32_t> records;
  uint32_t record_type = 0;
};

// Three points of a confocal scan: move, settle, marker, dwell `dwell_s`, reading as a driver user would.
Result<Scan> RunScan(const std::string& tagger_connection, double dwell_s,
                     TaggerMode mode = TaggerMode::kT3) {
  UMBRA_ASSIGN_OR_RETURN(DeviceContext ctx, MakeDeviceContext(tagger_connection));
  UMBRA_ASSIGN_OR_RETURN(std::unique_ptr<TimeTagger> tagger, OpenTagger(tagger_connection, ctx));
  UMBRA_ASSIGN_OR_RETURN(std::unique_ptr<GalvoScanner> galvo, OpenGalvo("sim,settle_ms=0.5", ctx));
  TaggerConfig config;
  config.mode = mode;
  UMBRA_RETURN_IF_ERROR(tagger->Configure(config));
  UMBRA_RETURN_IF_ERROR(tagger->Start());
  Scan scan;
  scan.record_type = tagger->record_type();
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0, 0.1, 0)}) {
    UMBRA_RETURN_IF_ERROR(galvo->MoveToWallPoint(p));
    UMBRA_RETURN_IF_ERROR(galvo->EmitMarker(1));
    for (int k = 0; k < 4; ++k) {
      ctx.clock->SleepFor(dwell_s / 4);
      UMBRA_RETURN_IF_ERROR(tagger->ReadRecords(&scan.records));
    }
  }
  UMBRA_RETURN_IF_ERROR(tagger->Stop());
  return scan;
}

std::vector<tttr::Event> Decode(const Scan& scan) {
  tttr::EventDecoder decoder(*tttr::FindRecordFormat(scan.record_type));
  std::vector<tttr::Event> events;
  EXPECT_EQ(decoder.Decode(scan.records, [&](const tttr::Event& e) { events.push_back(e); }),
            scan.records.size());
  return events;
}

TEST(SimTagger, SameSeedSameRecordsBitForBit) {
  auto a = RunScan("sim:scene=builtin:T,seed=7", 2e-3);
  auto b = RunScan("sim:scene=builtin:T,seed=7", 2e-3);
  auto c = RunScan("sim:scene=builtin:T,seed=8", 2e-3);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ASSERT_TRUE(b.ok() && c.ok());
  EXPECT_GT(a->records.size(), 100u);
  EXPECT_EQ(a->records, b->records);
  EXPECT_NE(a->records, c->records);
}

TEST(SimTagger, StreamHasMarkersOverflowsAndTheSceneAtItsTimeOfFlight) {
  auto scan = RunScan("sim:scene=builtin:plate,depth_m=0.6,size_m=0.4,seed=1,signal_per_pulse=0.05", 4e-3);
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  EXPECT_EQ(scan->record_type, tttr::kGenericT3);
  const std::vector<tttr::Event> events = Decode(*scan);
  int markers = 0;
  std::uint64_t overflows = 0, last_time = 0;
  std::vector<int> first_point_hist(25000, 0);
  int point = -1;
  for (const tttr::Event& e : events) {
    EXPECT_GE(e.time, last_time);  // time order
    last_time = e.time;
    if (e.kind == tttr::RecordKind::kMarker) {
      ++markers, ++point;
      EXPECT_EQ(e.markers, 1);
    }
    if (e.kind == tttr::RecordKind::kOverflow) overflows += e.overflows;
    if (e.kind == tttr::RecordKind::kPhoton && point == 0) ++first_point_hist[e.dtime];
  }
  EXPECT_EQ(markers, 3);
  // 3 x (0.5 ms settle + 4 ms dwell) at 10 MHz = 135000 syncs = 131 wraps of 1024.
  EXPECT_EQ(overflows, 131u);
  // Confocal at the wall centre: the plate 0.6 m away returns from a path of 1.2 m (its centre) to 1.265 m
  // (its corners); 4 ps bins, IRF sigma 25.5 ps = 6.4 bins.
  const double first_bin = SecondsToPicoseconds(MetresToSeconds(1.2)) / 4.0;
  const double last_bin = SecondsToPicoseconds(MetresToSeconds(2 * std::sqrt(0.36 + 0.08))) / 4.0;
  int signal = 0, early = 0, inside = 0;
  for (int b = 0; b < int(first_point_hist.size()); ++b) {
    signal += first_point_hist[b];
    early += b < first_bin - 26 ? first_point_hist[b] : 0;
    inside += (b >= first_bin - 26 && b <= last_bin + 26) ? first_point_hist[b] : 0;
  }
  EXPECT_LT(early, 0.01 * signal);  // nothing arrives before the time of flight
  EXPECT_GT(inside, 0.97 * signal);
  EXPECT_NEAR(signal, 0.05 * 40000, 5 * std::sqrt(0.05 * 40000));  // 4 ms = 40000 pulses
}

TEST(SimTagger, BlankedWhileTheMirrorMovesAndSensorModelFromFile) {
  umbra::testing::TempDir dir;
  // A noisy detector: 2e6 dark counts per second.
  umbra::testing::WriteTextFile(dir.file("sensor.json"),
                                R"({"dark_count_rate_hz": 2e6, "dead_time_ns": 50})");
  const std::string conn = "sim:scene=builtin:T,seed=3,sensor=" + dir.file("sensor.json");
  auto ctx = MakeDeviceContext(conn);
  ASSERT_TRUE(ctx.ok());
  auto tagger = OpenTagger(conn, *ctx);
  ASSERT_TRUE(tagger.ok()) << tagger.status().ToString();
  auto galvo = OpenGalvo("sim,settle_ms=10", *ctx);
  ASSERT_TRUE(galvo.ok());
  ASSERT_TRUE((*tagger)->Start().ok());
  ASSERT_TRUE((*galvo)->MoveToAngles({1.0, 0.0}).ok());
  ctx->clock->SleepFor(5e-3);  // mid-move: blanked, dark counts only
  std::vector<uint32_t> records;
  ASSERT_TRUE((*tagger)->ReadRecords(&records).ok());
  Scan scan{records, (*tagger)->record_type()};
  int photons = 0;
  for (const tttr::Event& e : Decode(scan)) photons += e.kind == tttr::RecordKind::kPhoton;
  // Non-paralysable dead time: rate R / (1 + R tau).
  const double expected = 2e6 / (1 + 2e6 * 50e-9) * 5e-3;
  EXPECT_NEAR(photons, expected, 5 * std::sqrt(expected));
}

TEST(SimTagger, T2StreamCarriesSyncRecords) {
  auto scan = RunScan("sim:scene=builtin:T,seed=2", 0.4e-3, TaggerMode::kT2);
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  EXPECT_EQ(scan->record_type, tttr::kGenericT2);
  int syncs = 0, photons = 0;
  for (const tttr::Event& e : Decode(*scan)) {
    syncs += e.kind == tttr::RecordKind::kSync;
    photons += e.kind == tttr::RecordKind::kPhoton;
  }
  EXPECT_EQ(syncs, 3 * (5000 + 4000));  // (0.5 ms + 0.4 ms) x 10 MHz per point
  EXPECT_GT(photons, 0);
}

TEST(SimTagger, BadSettingsAreClear) {
  DeviceContext ctx;
  EXPECT_NE(OpenTagger("sim:speed=fast", ctx)
                .status()
                .message()
                .find("expected max or a positive real-time factor"),
            std::string::npos);
  EXPECT_EQ(OpenTagger("sim:scene=/nonexistent/scene.ply", ctx).status().code(), StatusCode::kNotFound);
  EXPECT_FALSE(OpenTagger("sim:scene=builtin:nothing", ctx).ok());
}

}  // namespace
}  // namespace umbra::drivers
