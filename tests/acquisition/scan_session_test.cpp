// The acquisition session on the simulated devices: complete scans, interrupted and resumed scans, and every
// device fault of the issue, each showing that no finished point is lost.
#include "acquisition/scan_session.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "acquisition/point_journal.h"
#include "core/capture_io.h"
#include "core/tttr/record_codec.h"
#include "core/units.h"
#include "drivers/registry.h"
#include "tests/acquisition/ptu_test_util.h"
#include "tests/support/test_support.h"

namespace umbra::acquisition {
namespace {

namespace fs = std::filesystem;

ScanPlan SmallPlan() {
  ScanPlan plan;
  plan.mode = ScanMode::kConfocal;
  plan.grid = {4, 4};
  plan.wall_size_m = 0.8;  // within the sim galvo's +-20 deg from 1 m
  plan.order = ScanOrder::kSerpentine;
  plan.dwell_s = 0.004;
  plan.bins = 128;
  plan.bin_width_ps = 32;
  return plan;
}

constexpr const char* kTagger = "sim:scene=builtin:T,seed=7,speed=max";

// Fault injection around a real (simulated) device: the fault appears at the chosen call.
enum class TaggerFault { kNone, kFifoOverflow, kDisconnect, kSyncLost };

class FaultyTagger : public drivers::TimeTagger {
 public:
  FaultyTagger(drivers::TimeTagger& inner, TaggerFault fault, int at_read, int times)
      : inner_(inner), fault_(fault), at_read_(at_read), times_(times) {}
  std::string Describe() const override { return "faulty " + inner_.Describe(); }
  Result<drivers::TaggerInfo> Info() override { return inner_.Info(); }
  Status Configure(const drivers::TaggerConfig& c) override { return inner_.Configure(c); }
  uint32_t record_type() const override { return inner_.record_type(); }
  double resolution_s() const override { return inner_.resolution_s(); }
  double global_resolution_s() const override { return inner_.global_resolution_s(); }
  Status Start() override { return inner_.Start(); }
  Status Stop() override { return inner_.Stop(); }
  Status ReadRecords(std::vector<uint32_t>* records) override {
    const bool active = ++reads_ >= at_read_ && injected_ < times_;
    if (active && fault_ == TaggerFault::kFifoOverflow) {
      ++injected_;
      return DeviceError(Describe() + ": FIFO overflow, records were lost");
    }
    if (active && fault_ == TaggerFault::kDisconnect) {
      ++injected_;
      return NotFoundError(Describe() + ": device disconnected");
    }
    if (active && fault_ == TaggerFault::kSyncLost) {
      sync_lost_ = true;
      return Status::Ok();  // no records at all while the sync is gone
    }
    return inner_.ReadRecords(records);
  }
  Result<drivers::CountRates> GetCountRates() override {
    auto rates = inner_.GetCountRates();
    if (rates.ok() && sync_lost_) {
      rates->sync_hz = 0;
      ++injected_;
      sync_lost_ = false;
    }
    return rates;
  }
  int injected() const { return injected_; }

 private:
  drivers::TimeTagger& inner_;
  TaggerFault fault_;
  int at_read_, times_;
  int reads_ = 0, injected_ = 0;
  bool sync_lost_ = false;
};

class FaultyScanner : public drivers::GalvoScanner {
 public:
  FaultyScanner(drivers::GalvoScanner& inner, Status fault, int at_move, int times)
      : inner_(inner), fault_(std::move(fault)), at_move_(at_move), times_(times) {
    set_geometry(inner.geometry());
  }
  std::string Describe() const override { return inner_.Describe(); }
  drivers::GalvoLimits limits() const override { return inner_.limits(); }
  Status MoveToAngles(const drivers::MirrorAngles& a) override {
    if (++moves_ >= at_move_ && injected_ < times_) {
      ++injected_;
      return fault_;
    }
    return inner_.MoveToAngles(a);
  }
  Status WaitSettled() override { return inner_.WaitSettled(); }
  Result<drivers::MirrorAngles> ReadPosition() override { return inner_.ReadPosition(); }
  Status Park() override { return inner_.Park(); }
  Status EmitMarker(int channel) override { return inner_.EmitMarker(channel); }

 private:
  drivers::GalvoScanner& inner_;
  Status fault_;
  int at_move_, times_;
  int moves_ = 0, injected_ = 0;
};

// One set of simulated devices; `run` is called with them (possibly wrapped).
struct SimDevices {
  drivers::DeviceContext context;
  std::unique_ptr<drivers::GalvoScanner> scanner;
  std::unique_ptr<drivers::TimeTagger> tagger;
  SimDevices() {
    auto ctx = drivers::MakeDeviceContext(kTagger);
    EXPECT_TRUE(ctx.ok()) << ctx.status().message();
    context = std::move(ctx).value();
    auto s = drivers::OpenGalvo("sim", context);
    auto t = drivers::OpenTagger(kTagger, context);
    EXPECT_TRUE(s.ok() && t.ok());
    scanner = std::move(s).value();
    tagger = std::move(t).value();
    EXPECT_TRUE(tagger->Configure(drivers::TaggerConfig{}).ok());
  }
};

ScanSessionOptions Options(const umbra::testing::TempDir& dir, const std::string& name) {
  ScanSessionOptions o;
  o.out_path = dir.file(name + ".h5");
  o.time_includes_wall_legs = false;
  return o;
}

Result<ScanSessionSummary> RunOnce(const ScanPlan& plan, const ScanSessionOptions& options) {
  SimDevices d;
  return RunScanSession(*d.scanner, *d.tagger, plan, options, *d.context.GetClock());
}

// The records of a PTU file, and how many of them are markers (one per scan point).

size_t Markers(const std::vector<std::uint32_t>& records) {
  const tttr::RecordLayout layout = tttr::FindRecordFormat(tttr::kGenericT3)->layout;
  return static_cast<size_t>(std::count_if(records.begin(), records.end(), [&](std::uint32_t r) {
    return tttr::DecodeRecord(layout, r).kind == tttr::RecordKind::kMarker;
  }));
}

TEST(ScanSession, CompleteScanWritesTheCaptureAndRemovesTheJournal) {
  umbra::testing::TempDir dir;
  const ScanPlan plan = SmallPlan();
  const ScanSessionOptions options = Options(dir, "full");
  auto summary = RunOnce(plan, options);
  ASSERT_TRUE(summary.ok()) << summary.status().message();
  EXPECT_TRUE(summary->complete);
  EXPECT_EQ(summary->steps_done, 16);
  EXPECT_GT(summary->photons, 100u);
  EXPECT_FALSE(fs::exists(options.journal()));
  auto capture = ReadCapture(options.out_path);
  ASSERT_TRUE(capture.ok()) << capture.status().message();
  EXPECT_EQ(capture->num_measurements(), 16);
  EXPECT_EQ(capture->time.bins, 128);
  ASSERT_TRUE(capture->has_raw_counts());
  std::uint64_t total = 0;
  for (auto c : capture->raw_counts) total += c;
  EXPECT_EQ(total, summary->photons);
  EXPECT_EQ(capture->acquisition_order.size(), 16u);
  // x is the fast axis (index = ix * ny + iy); serpentine: the second line (iy = 1) runs backwards.
  EXPECT_EQ(capture->acquisition_order[1], 4);
  EXPECT_EQ(capture->acquisition_order[4], 13);
  EXPECT_TRUE(capture->provenance.contains("acquisition"));
}

TEST(ScanSession, InterruptedTwiceAndResumedEqualsUninterruptedBitForBit) {
  umbra::testing::TempDir dir;
  const ScanPlan plan = SmallPlan();
  const ScanSessionOptions full = Options(dir, "full");
  ASSERT_TRUE(RunOnce(plan, full).ok());

  ScanSessionOptions part = Options(dir, "parts");
  part.max_new_points = 5;
  auto first = RunOnce(plan, part);
  ASSERT_TRUE(first.ok()) << first.status().message();
  EXPECT_FALSE(first->complete);
  EXPECT_FALSE(fs::exists(part.out_path));
  part.resume = true;
  auto second = RunOnce(plan, part);
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second->steps_resumed, 5);
  EXPECT_EQ(second->steps_done, 10);
  part.max_new_points = 0;
  auto third = RunOnce(plan, part);
  ASSERT_TRUE(third.ok()) << third.status().message();
  EXPECT_TRUE(third->complete);

  auto a = ReadCapture(full.out_path);
  auto b = ReadCapture(part.out_path);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->raw_counts, b->raw_counts);
  EXPECT_EQ(a->histograms, b->histograms);
}

// The raw PTU is durable per point like the journal, and a resumed scan continues the same file: after
// two interruptions it holds exactly the records of the uninterrupted scan.
TEST(ScanSession, RawPtuOfAnInterruptedScanEqualsTheUninterruptedOne) {
  umbra::testing::TempDir dir;
  const ScanPlan plan = SmallPlan();
  ScanSessionOptions full = Options(dir, "full");
  full.ptu_path = dir.file("full.ptu");
  ASSERT_TRUE(RunOnce(plan, full).ok());
  const std::vector<std::uint32_t> expected = acquisition::testing::ReadPtuRecords(full.ptu_path);
  EXPECT_EQ(Markers(expected), 16u);

  ScanSessionOptions part = Options(dir, "parts");
  part.ptu_path = dir.file("parts.ptu");
  part.max_new_points = 5;
  ASSERT_TRUE(RunOnce(plan, part).ok());
  EXPECT_EQ(Markers(acquisition::testing::ReadPtuRecords(part.ptu_path)), 5u);
  part.resume = true;
  ASSERT_TRUE(RunOnce(plan, part).ok());
  part.max_new_points = 0;
  auto last = RunOnce(plan, part);
  ASSERT_TRUE(last.ok()) << last.status().message();
  EXPECT_TRUE(last->complete);
  EXPECT_EQ(acquisition::testing::ReadPtuRecords(part.ptu_path), expected);
  EXPECT_FALSE(fs::exists(dir.file("parts.ptu.part2")));
}

TEST(ScanSession, KilledMidPointLosesOnlyThatPoint) {
  umbra::testing::TempDir dir;
  const ScanPlan plan = SmallPlan();
  ScanSessionOptions part = Options(dir, "killed");
  part.ptu_path = dir.file("killed.ptu");
  part.max_new_points = 6;
  ASSERT_TRUE(RunOnce(plan, part).ok());
  // A kill -9 while the 7th point was being saved: its raw records partly written after the PTU's last
  // counted record, and a torn record at the end of the journal.
  {
    std::ofstream(part.ptu_path, std::ios::app | std::ios::binary) << std::string("\x01\x02\x00\x10\x05", 5);
    std::ofstream(part.journal(), std::ios::app | std::ios::binary)
        << std::string("PNT2\x06\0\0\0garbage", 15);
  }
  part.resume = true;
  part.max_new_points = 0;
  auto resumed = RunOnce(plan, part);
  ASSERT_TRUE(resumed.ok()) << resumed.status().message();
  EXPECT_EQ(resumed->steps_resumed, 6);
  EXPECT_TRUE(resumed->complete);
  ScanSessionOptions full = Options(dir, "full");
  full.ptu_path = dir.file("full.ptu");
  ASSERT_TRUE(RunOnce(plan, full).ok());
  EXPECT_EQ(ReadCapture(full.out_path)->raw_counts, ReadCapture(part.out_path)->raw_counts);
  EXPECT_EQ(acquisition::testing::ReadPtuRecords(full.ptu_path),
            acquisition::testing::ReadPtuRecords(part.ptu_path));
}

// Runs the plan with a fault; returns the summary or error and how many points the journal kept.
struct FaultRun {
  Result<ScanSessionSummary> result = InternalError("not run");
  size_t journal_points = 0;
  size_t ptu_points = 0;  // points (markers) in the raw PTU
};

FaultRun RunWithTaggerFault(const umbra::testing::TempDir& dir, TaggerFault fault, int at_read, int times,
                            int max_retries) {
  SimDevices d;
  FaultyTagger tagger(*d.tagger, fault, at_read, times);
  ScanSessionOptions o = Options(dir, "fault");
  o.ptu_path = dir.file("fault.ptu");
  o.faults.max_retries = max_retries;
  o.sync_timeout_s = 0.01;
  FaultRun run;
  run.result = RunScanSession(*d.scanner, tagger, SmallPlan(), o, *d.context.GetClock());
  nlohmann::json header;
  if (auto pts = PointJournal::ReadPoints(o.journal(), &header); pts.ok()) run.journal_points = pts->size();
  run.ptu_points = Markers(acquisition::testing::ReadPtuRecords(o.ptu_path));
  return run;
}

TEST(ScanSessionFaults, FifoOverflowIsRetriedAndTheScanCompletes) {
  umbra::testing::TempDir dir;
  FaultRun run = RunWithTaggerFault(dir, TaggerFault::kFifoOverflow, 20, 1, 2);
  ASSERT_TRUE(run.result.ok()) << run.result.status().message();
  EXPECT_TRUE(run.result->complete);
  EXPECT_EQ(run.result->retries, 1);
  ASSERT_EQ(run.result->faults.size(), 1u);
  EXPECT_NE(run.result->faults[0].find("FIFO overflow"), std::string::npos);
}

TEST(ScanSessionFaults, RepeatedFifoOverflowStopsWithEveryFinishedPointKept) {
  umbra::testing::TempDir dir;
  FaultRun run = RunWithTaggerFault(dir, TaggerFault::kFifoOverflow, 20, 100, 2);
  ASSERT_FALSE(run.result.ok());
  const std::string msg = run.result.status().message();
  EXPECT_NE(msg.find("FIFO overflow"), std::string::npos) << msg;
  EXPECT_NE(msg.find("--resume"), std::string::npos) << msg;
  EXPECT_GT(run.journal_points, 0u);
  EXPECT_NE(msg.find(std::to_string(run.journal_points) + " of 16 points"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(dir.file("fault.h5")));
  EXPECT_EQ(run.ptu_points, run.journal_points);  // the raw records of every finished point are kept too
}

TEST(ScanSessionFaults, UsbDisconnectStopsAtOnceAndResumeFinishes) {
  umbra::testing::TempDir dir;
  FaultRun run = RunWithTaggerFault(dir, TaggerFault::kDisconnect, 30, 1, 5);
  ASSERT_FALSE(run.result.ok());
  EXPECT_EQ(run.result.status().code(), StatusCode::kNotFound);
  EXPECT_NE(run.result.status().message().find("disconnected"), std::string::npos);
  const size_t kept = run.journal_points;
  EXPECT_GT(kept, 0u);
  EXPECT_EQ(run.ptu_points, kept);
  // Plugged back in: the scan continues from the journal.
  ScanSessionOptions o = Options(dir, "fault");
  o.ptu_path = dir.file("fault.ptu");
  o.resume = true;
  auto resumed = RunOnce(SmallPlan(), o);
  ASSERT_TRUE(resumed.ok()) << resumed.status().message();
  EXPECT_EQ(resumed->steps_resumed, static_cast<int>(kept));
  EXPECT_TRUE(resumed->complete);
  EXPECT_EQ(Markers(acquisition::testing::ReadPtuRecords(o.ptu_path)), 16u);
}

// Issue 18: a new scan whose first point fails leaves no journal and no raw file of zero points behind.
TEST(ScanSessionFaults, FirstPointFailingLeavesNothing) {
  umbra::testing::TempDir dir;
  SimDevices d;
  FaultyTagger tagger(*d.tagger, TaggerFault::kDisconnect, 0, 100);
  ScanSessionOptions o = Options(dir, "fault");
  o.ptu_path = dir.file("fault.ptu");
  o.faults.max_retries = 0;
  auto result = RunScanSession(*d.scanner, tagger, SmallPlan(), o, *d.context.GetClock());
  ASSERT_FALSE(result.ok());
  const std::string msg = result.status().message();
  EXPECT_NE(msg.find("disconnected"), std::string::npos) << msg;
  EXPECT_NE(msg.find("nothing was measured and nothing is kept"), std::string::npos) << msg;
  EXPECT_EQ(umbra::testing::ListDir(dir.path()), std::vector<std::string>{});
}

TEST(ScanSessionFaults, LaserSyncLostIsNamed) {
  umbra::testing::TempDir dir;
  FaultRun run = RunWithTaggerFault(dir, TaggerFault::kSyncLost, 25, 100, 1);
  ASSERT_FALSE(run.result.ok());
  EXPECT_NE(run.result.status().message().find("laser sync lost"), std::string::npos)
      << run.result.status().message();
  EXPECT_GT(run.journal_points, 0u);
  EXPECT_EQ(run.ptu_points, run.journal_points);
}

TEST(ScanSessionFaults, GalvoErrorReplyAndTimeoutAreRetriedOrStop) {
  for (const Status& fault : {DeviceError("sim galvo: error reply 'ERR 3 coil overload'"),
                              TimeoutError("sim galvo: no reply within 200 ms")}) {
    umbra::testing::TempDir dir;
    SimDevices d;
    FaultyScanner once(*d.scanner, fault, 3, 1);
    ScanSessionOptions o = Options(dir, "galvo");
    auto ok = RunScanSession(once, *d.tagger, SmallPlan(), o, *d.context.GetClock());
    ASSERT_TRUE(ok.ok()) << ok.status().message();
    EXPECT_EQ(ok->retries, 1);

    umbra::testing::TempDir dir2;
    SimDevices d2;
    FaultyScanner always(*d2.scanner, fault, 3, 1000);
    ScanSessionOptions o2 = Options(dir2, "galvo");
    auto stopped = RunScanSession(always, *d2.tagger, SmallPlan(), o2, *d2.context.GetClock());
    ASSERT_FALSE(stopped.ok());
    EXPECT_NE(stopped.status().message().find(fault.message()), std::string::npos);
    nlohmann::json header;
    auto pts = PointJournal::ReadPoints(o2.journal(), &header);
    ASSERT_TRUE(pts.ok());
    EXPECT_EQ(pts->size(), 2u);  // the two points before the failing move
  }
}

// A T2 tagger (timetags, the sync as records) gives the same capture as T3 dtimes: each photon's time since
// the latest sync, histogrammed per point; the simulated photons are the same in both modes.
TEST(ScanSession, T2ModeGivesTheT3Capture) {
  umbra::testing::TempDir dir;
  const ScanPlan plan = SmallPlan();
  const ScanSessionOptions t3 = Options(dir, "t3");
  ASSERT_TRUE(RunOnce(plan, t3).ok());
  SimDevices d;
  drivers::TaggerConfig config;
  config.mode = drivers::TaggerMode::kT2;
  ASSERT_TRUE(d.tagger->Configure(config).ok());
  ScanSessionOptions t2 = Options(dir, "t2");
  t2.ptu_path = dir.file("t2.ptu");
  auto summary = RunScanSession(*d.scanner, *d.tagger, plan, t2, *d.context.GetClock());
  ASSERT_TRUE(summary.ok()) << summary.status().message();
  EXPECT_TRUE(summary->complete);
  auto a = ReadCapture(t3.out_path);
  auto b = ReadCapture(t2.out_path);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->raw_counts.size(), b->raw_counts.size());
  // Photons on a bin edge may round to either side (dtime vs timetag difference), so: the same totals
  // per point within a few photons, and bin by bin within a few counts.
  std::uint64_t total = 0;
  size_t differing = 0;
  for (size_t i = 0; i < a->raw_counts.size(); ++i) {
    total += a->raw_counts[i];
    differing += a->raw_counts[i] != b->raw_counts[i];
    EXPECT_LE(std::abs(static_cast<int>(a->raw_counts[i]) - static_cast<int>(b->raw_counts[i])), 3) << i;
  }
  EXPECT_GT(total, 1000u);
  EXPECT_LT(differing, a->raw_counts.size() / 20);
  // The raw file is a T2 PTU with the sync rate in its header.
  auto ptu = PtuReader::Open(t2.ptu_path);
  ASSERT_TRUE(ptu.ok()) << ptu.status().message();
  EXPECT_FALSE((*ptu)->info().is_t3());
  EXPECT_NEAR((*ptu)->info().sync_rate_hz, 1e7, 1.0);
}

TEST(ScanSession, RefusesToOverwriteOrToResumeNothing) {
  umbra::testing::TempDir dir;
  ScanSessionOptions o = Options(dir, "x");
  o.resume = true;
  auto r = RunOnce(SmallPlan(), o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("no scan journal"), std::string::npos);
  umbra::testing::WriteTextFile(o.out_path, "existing");
  o.resume = false;
  r = RunOnce(SmallPlan(), o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("already exists"), std::string::npos);
  EXPECT_EQ(umbra::testing::ReadTextFile(o.out_path), "existing");
}

// Non-confocal: a 2x2 laser grid, each laser point with a 4x4 sensor grid, over a plate 0.5 m from the wall.
ScanPlan NonConfocalPlan() {
  ScanPlan plan;
  plan.mode = ScanMode::kNonConfocal;
  plan.laser_grid = GridSize{2, 2};
  plan.grid = {4, 4};
  plan.wall_size_m = 0.8;
  plan.dwell_s = 0.005;
  plan.bins = 128;
  plan.bin_width_ps = 64;
  return plan;
}

constexpr const char* kPlateTagger = "sim:scene=builtin:plate,depth_m=0.5,size_m=0.5,seed=5,speed=max";

// A laser galvo and a detection galvo on the same bench.
struct NonConfocalDevices {
  drivers::DeviceContext context;
  std::unique_ptr<drivers::GalvoScanner> laser, detect;
  std::unique_ptr<drivers::TimeTagger> tagger;
  NonConfocalDevices() {
    auto ctx = drivers::MakeDeviceContext(kPlateTagger);
    EXPECT_TRUE(ctx.ok()) << ctx.status().message();
    context = std::move(ctx).value();
    auto l = drivers::OpenGalvo("sim", context);
    auto d = drivers::OpenGalvo("sim,role=detect", context);
    auto t = drivers::OpenTagger(kPlateTagger, context);
    EXPECT_TRUE(l.ok() && d.ok() && t.ok());
    laser = std::move(l).value();
    detect = std::move(d).value();
    tagger = std::move(t).value();
    EXPECT_TRUE(tagger->Configure(drivers::TaggerConfig{}).ok());
  }
};

Result<ScanSessionSummary> RunNonConfocal(ScanSessionOptions options) {
  NonConfocalDevices d;
  options.detection_scanner = d.detect.get();
  return RunScanSession(*d.laser, *d.tagger, NonConfocalPlan(), options, *d.context.GetClock());
}

TEST(ScanSessionNonConfocal, TimeOfFlightFollowsTheLaserAndTheSensorPoint) {
  umbra::testing::TempDir dir;
  const ScanSessionOptions options = Options(dir, "nc");
  auto summary = RunNonConfocal(options);
  ASSERT_TRUE(summary.ok()) << summary.status().message();
  EXPECT_TRUE(summary->complete);
  EXPECT_EQ(summary->steps_done, 64);
  auto capture = ReadCapture(options.out_path);
  ASSERT_TRUE(capture.ok()) << capture.status().message();
  EXPECT_EQ(capture->geometry.layout, ScanLayout::kLaserSensorGrids);
  ASSERT_EQ(capture->num_measurements(), 64);
  EXPECT_EQ(capture->provenance["acquisition"]["detection_scanner"], "sim detection galvo (settle 1 ms)");
  // The first return of a plate at depth d parallel to the wall comes from the point midway between l and s:
  // |l - x| + |x - s| = 2 sqrt(d^2 + |l - s|^2 / 4) (the transient starts at the wall, no wall legs).
  const double bin_m = SecondsToMetres(PicosecondsToSeconds(NonConfocalPlan().bin_width_ps));
  double expected_min = 1e9, expected_max = 0;
  for (int m = 0; m < 64; ++m) {
    const MeasurementPair p = capture->geometry.pair(m);
    const Eigen::Vector3d& l = capture->geometry.laser_points[p.laser];
    const Eigen::Vector3d& s = capture->geometry.sensor_points[p.sensor];
    const double path_m = 2.0 * std::sqrt(0.25 + (l - s).squaredNorm() / 4.0);
    const double expected_bin = path_m / bin_m;
    expected_min = std::min(expected_min, expected_bin);
    expected_max = std::max(expected_max, expected_bin);
    // The peak of the histogram smoothed over 3 bins (photon noise).
    const float* h = capture->histograms.data() + static_cast<size_t>(m) * capture->time.bins;
    int peak = 1;
    for (int b = 1; b + 1 < capture->time.bins; ++b)
      if (h[b - 1] + h[b] + h[b + 1] > h[peak - 1] + h[peak] + h[peak + 1]) peak = b;
    EXPECT_NEAR(peak, expected_bin, 3.0) << "measurement " << m;
  }
  // The pairs' paths differ by many bins: a scan that ignored the sensor point would fail above.
  EXPECT_GT(expected_max - expected_min, 10.0);
}

TEST(ScanSessionNonConfocal, InterruptedAndResumedEqualsUninterrupted) {
  umbra::testing::TempDir dir;
  const ScanSessionOptions full = Options(dir, "full");
  ASSERT_TRUE(RunNonConfocal(full).ok());
  ScanSessionOptions part = Options(dir, "parts");
  part.max_new_points = 21;  // stops inside the second laser point's sensor grid
  auto first = RunNonConfocal(part);
  ASSERT_TRUE(first.ok()) << first.status().message();
  EXPECT_FALSE(first->complete);
  part.resume = true;
  part.max_new_points = 0;
  auto second = RunNonConfocal(part);
  ASSERT_TRUE(second.ok()) << second.status().message();
  EXPECT_EQ(second->steps_resumed, 21);
  EXPECT_TRUE(second->complete);
  auto a = ReadCapture(full.out_path);
  auto b = ReadCapture(part.out_path);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->raw_counts, b->raw_counts);
}

// A fault of the detection galvo (the second scanner) is retried once, and stops the scan keeping every
// finished point when it persists.
TEST(ScanSessionNonConfocal, DetectionGalvoFaultIsRetriedOrStopsKeepingFinishedPoints) {
  const Status fault = TimeoutError("sim detection galvo: no reply within 200 ms");
  // The detection galvo fails from its 10th move on, `times` times; returns the result and the journal's
  // points.
  auto run = [&](int times, const umbra::testing::TempDir& dir) {
    NonConfocalDevices d;
    FaultyScanner detect(*d.detect, fault, 10, times);
    ScanSessionOptions o = Options(dir, "nc");
    o.detection_scanner = &detect;
    auto result = RunScanSession(*d.laser, *d.tagger, NonConfocalPlan(), o, *d.context.GetClock());
    nlohmann::json header;
    auto points = PointJournal::ReadPoints(o.journal(), &header);
    return std::make_pair(std::move(result), points.ok() ? points->size() : 0);
  };
  umbra::testing::TempDir once_dir, always_dir;
  const auto [once, once_points] = run(1, once_dir);
  ASSERT_TRUE(once.ok()) << once.status().message();
  EXPECT_TRUE(once->complete);
  EXPECT_EQ(once->retries, 1);
  const auto [always, kept] = run(1000, always_dir);
  ASSERT_FALSE(always.ok());
  EXPECT_NE(always.status().message().find(fault.message()), std::string::npos) << always.status().message();
  EXPECT_EQ(kept, 9u);  // the points before the failing move
  EXPECT_FALSE(fs::exists(always_dir.file("nc.h5")));
}

TEST(ScanSessionNonConfocal, WithoutADetectionScannerFailsClearly) {
  umbra::testing::TempDir dir;
  const ScanSessionOptions o = Options(dir, "nc");
  NonConfocalDevices d;
  auto r = RunScanSession(*d.laser, *d.tagger, NonConfocalPlan(), o, *d.context.GetClock());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("non-confocal plan needs a second (detection) scanner"),
            std::string::npos)
      << r.status().message();
  EXPECT_FALSE(fs::exists(o.out_path));
  EXPECT_FALSE(fs::exists(o.journal()));
}

}  // namespace
}  // namespace umbra::acquisition
