// A serial galvo fault in the middle of a scan, on the real libserialport path: a UDAC/1 controller on a
// pty times out once (the session measures the point again and the scan goes on), then answers garbage to
// every move (the scan stops with a message naming the port; the journal keeps every finished point).
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <mutex>

#include "acquisition/point_journal.h"
#include "acquisition/scan_session.h"
#include "drivers/registry.h"
#include "drivers/serial/dac_protocol.h"
#include "drivers/serial/line_framer.h"
#include "drivers/serial/serial_galvo.h"
#include "tests/drivers/pty_device.h"
#include "tests/support/test_support.h"

namespace umbra::drivers {
namespace {

// A UDAC/1 board that settles at once; MOVE number `silent_move` gets no reply, and every MOVE from
// `garbage_from` on gets line noise.
class ScheduledFaultBoard {
 public:
  ScheduledFaultBoard(int silent_move, int garbage_from)
      : silent_move_(silent_move), garbage_from_(garbage_from) {}
  std::string Handle(const std::string& bytes) {
    std::lock_guard<std::mutex> lock(mutex_);
    framer_.Feed(bytes);
    std::string out;
    while (auto line = framer_.Next()) {
      bool checksum = false;
      auto body = dac::Unframe(*line, &checksum);
      auto c = body.ok() ? dac::ParseCommand(*body) : Result<dac::Command>(body.status());
      dac::Reply r;
      if (!c.ok()) {
        r.kind = dac::Reply::Kind::kError, r.error_code = 1, r.error_message = "unknown command";
        out += dac::EncodeReply(r, checksum);
        continue;
      }
      switch (c->op) {
        case dac::Op::kId:
          r.kind = dac::Reply::Kind::kId, r.id = "umbra,udac-session,0001,1.0";
          break;
        case dac::Op::kLimits:
          r.kind = dac::Reply::Kind::kLimits, r.limits = {-15, 15, -10, 10};
          break;
        case dac::Op::kMove: {
          const int n = ++moves;
          if (n == silent_move_) continue;
          if (n >= garbage_from_) {
            out += "\x13\xff#?MOVE\n";
            continue;
          }
          target_ = c->target;
          break;
        }
        case dac::Op::kPosition:
          r.kind = dac::Reply::Kind::kPosition, r.position = target_;
          break;
        case dac::Op::kSettled:
          r.kind = dac::Reply::Kind::kSettled, r.settled = true;
          break;
        default:
          break;
      }
      out += dac::EncodeReply(r, checksum);
    }
    return out;
  }
  std::atomic<int> moves{0};

 private:
  int silent_move_, garbage_from_;
  std::mutex mutex_;
  LineFramer framer_;
  MirrorAngles target_;
};

TEST(SerialGalvoSession, TimeoutIsRetriedThenGarbageStopsTheScanKeepingFinishedPoints) {
  ScheduledFaultBoard board(/*silent_move=*/3, /*garbage_from=*/6);
  testing::PtyDevice pty([&](const std::string& b) { return board.Handle(b); });
  // The tagger's bench has its own (simulated) beam, held at the wall centre: the serial galvo moves a real
  // controller, not the simulation, and the point here is the fault path.
  auto ctx = MakeDeviceContext("sim:scene=builtin:T,seed=2,speed=max");
  ASSERT_TRUE(ctx.ok());
  auto tagger = OpenTagger("sim:scene=builtin:T,seed=2,speed=max", *ctx);
  ASSERT_TRUE(tagger.ok()) << tagger.status().ToString();
  auto beam = OpenGalvo("sim,settle_ms=0", *ctx);
  ASSERT_TRUE(beam.ok());
  ASSERT_TRUE((*beam)->MoveToWallPoint({0, 0, 0}).ok());

  SerialGalvoOptions o;
  o.path = pty.slave_path();
  o.timeout_ms = 100;
  o.clock = ctx->GetClock();
  auto galvo = OpenDacGalvo(o);
  ASSERT_TRUE(galvo.ok()) << galvo.status().ToString();

  acquisition::ScanPlan plan;
  plan.mode = acquisition::ScanMode::kConfocal;
  plan.grid = {3, 3};
  plan.wall_size_m = 0.2;
  plan.dwell_s = 0.002;
  plan.bins = 64;
  plan.bin_width_ps = 64;
  umbra::testing::TempDir dir;
  acquisition::ScanSessionOptions options;
  options.out_path = dir.file("scan.h5");
  options.time_includes_wall_legs = false;
  options.faults.max_retries = 2;
  options.faults.retry_delay_s = 0.001;

  // Points 0, 1; point 2's move times out and its retry succeeds; point 3; point 4's move and both
  // retries get garbage.
  auto summary = acquisition::RunScanSession(**galvo, **tagger, plan, options, *ctx->GetClock());
  ASSERT_FALSE(summary.ok());
  const Status& s = summary.status();
  EXPECT_EQ(s.code(), StatusCode::kDeviceError) << s.ToString();
  EXPECT_NE(s.message().find("serial:" + pty.slave_path()), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("garbage reply"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("4 of 9 points are kept"), std::string::npos) << s.message();
  EXPECT_EQ(board.moves, 8);

  nlohmann::json header;
  auto points = acquisition::PointJournal::ReadPoints(options.journal(), &header);
  ASSERT_TRUE(points.ok()) << points.status().ToString();
  ASSERT_EQ(points->size(), 4u);
  for (size_t k = 0; k < points->size(); ++k) {
    EXPECT_EQ((*points)[k].step, k);
    EXPECT_GT((*points)[k].photons, 0u);
  }
  EXPECT_FALSE(std::filesystem::exists(options.out_path));
}

}  // namespace
}  // namespace umbra::drivers
