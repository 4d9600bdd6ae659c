// The serial galvo drivers through libserialport against simulated controllers on a pseudo-terminal.
#include "drivers/serial/serial_galvo.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <mutex>

#include "drivers/serial/dac_protocol.h"
#include "drivers/serial/line_framer.h"
#include "drivers/serial/optotune_protocol.h"
#include "tests/drivers/pty_device.h"

namespace umbra::drivers {
namespace {

enum class Fault { kNone, kSilent, kGarbage, kErrorReply };

// A UDAC/1 board: settles two SETTLED? polls after each move.
class FakeDacBoard {
 public:
  std::string Handle(const std::string& bytes) {
    std::lock_guard<std::mutex> lock(mutex_);
    framer_.Feed(bytes);
    std::string out;
    while (auto line = framer_.Next()) {
      bool had = false;
      auto body = dac::Unframe(*line, &had);
      out += Answer(body.ok() ? *body : "", had, body.ok());
    }
    return out;
  }
  std::atomic<Fault> fault{Fault::kNone};
  std::atomic<int> moves{0};
  std::atomic<int> marks{0};

 private:
  std::string Answer(const std::string& line, bool checksum, bool checksum_ok) {
    if (fault == Fault::kSilent && line.rfind("POS?", 0) == 0) return "";
    if (fault == Fault::kGarbage && line.rfind("POS?", 0) == 0) return "\x13\xff#?POS\n";
    dac::Reply r;
    if (!checksum_ok) {
      r.kind = dac::Reply::Kind::kError, r.error_code = 4, r.error_message = "checksum";
      return dac::EncodeReply(r, checksum);
    }
    auto c = dac::ParseCommand(line);
    if (!c.ok()) {
      r.kind = dac::Reply::Kind::kError, r.error_code = 1, r.error_message = "unknown command";
      return dac::EncodeReply(r, checksum);
    }
    switch (c->op) {
      case dac::Op::kId:
        r.kind = dac::Reply::Kind::kId, r.id = "umbra,udac-test,0001,1.0";
        break;
      case dac::Op::kLimits:
        r.kind = dac::Reply::Kind::kLimits, r.limits = {-15, 15, -10, 10};
        break;
      case dac::Op::kMove:
        if (fault == Fault::kErrorReply) {
          r.kind = dac::Reply::Kind::kError, r.error_code = 5, r.error_message = "DAC not powered";
          break;
        }
        target_ = c->target, polls_ = 2, ++moves;
        break;
      case dac::Op::kPark:
        target_ = {}, polls_ = 2;
        break;
      case dac::Op::kPosition:
        r.kind = dac::Reply::Kind::kPosition;
        r.position = polls_ > 0 ? dac_position_ : target_;
        break;
      case dac::Op::kSettled:
        r.kind = dac::Reply::Kind::kSettled;
        r.settled = polls_ == 0;
        if (polls_ > 0 && --polls_ == 0) dac_position_ = target_;
        break;
      case dac::Op::kMark:
        ++marks;
        break;
    }
    return dac::EncodeReply(r, checksum);
  }
  std::mutex mutex_;
  LineFramer framer_;
  MirrorAngles target_, dac_position_;
  int polls_ = 0;
};

SerialGalvoOptions Options(const std::string& path) {
  SerialGalvoOptions o;
  o.path = path;
  o.timeout_ms = 100;
  o.clock = std::make_shared<ManualClock>();
  return o;
}

TEST(DacGalvo, MovesSettlesReadsBackAndMarksOverARealPty) {
  FakeDacBoard board;
  testing::PtyDevice pty([&](const std::string& b) { return board.Handle(b); });
  for (bool checksum : {false, true}) {
    SerialGalvoOptions o = Options(pty.slave_path());
    o.checksum = checksum;
    auto galvo = OpenDacGalvo(o);
    ASSERT_TRUE(galvo.ok()) << galvo.status().ToString();
    EXPECT_NE((*galvo)->Describe().find("udac-test"), std::string::npos);
    EXPECT_DOUBLE_EQ((*galvo)->limits().y_max_deg, 10.0);
    ASSERT_TRUE((*galvo)->MoveToAngles({3.25, -1.5}).ok());
    ASSERT_TRUE((*galvo)->WaitSettled().ok());
    auto pos = (*galvo)->ReadPosition();
    ASSERT_TRUE(pos.ok()) << pos.status().ToString();
    EXPECT_DOUBLE_EQ(pos->x_deg, 3.25);
    EXPECT_DOUBLE_EQ(pos->y_deg, -1.5);
    EXPECT_TRUE((*galvo)->EmitMarker(1).ok());
    EXPECT_TRUE((*galvo)->Park().ok());
  }
  EXPECT_EQ(board.moves, 2);
  EXPECT_EQ(board.marks, 2);
}

TEST(DacGalvo, LimitsAreCheckedBeforeAnythingIsSent) {
  FakeDacBoard board;
  testing::PtyDevice pty([&](const std::string& b) { return board.Handle(b); });
  auto galvo = OpenDacGalvo(Options(pty.slave_path()));
  ASSERT_TRUE(galvo.ok());
  Status s = (*galvo)->MoveToAngles({16.0, 0.0});
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("outside the limits"), std::string::npos);
  EXPECT_EQ(board.moves, 0);
}

TEST(DacGalvo, FaultsGiveClearStatusesNamingTheDevice) {
  FakeDacBoard board;
  testing::PtyDevice pty([&](const std::string& b) { return board.Handle(b); });
  auto galvo = OpenDacGalvo(Options(pty.slave_path()));
  ASSERT_TRUE(galvo.ok());
  const std::string device = "serial:" + pty.slave_path();

  board.fault = Fault::kSilent;
  Status timeout = (*galvo)->ReadPosition().status();
  EXPECT_EQ(timeout.code(), StatusCode::kTimeout);
  EXPECT_NE(timeout.message().find(device), std::string::npos);
  EXPECT_NE(timeout.message().find("no reply to 'POS?' within 100 ms"), std::string::npos)
      << timeout.message();

  board.fault = Fault::kGarbage;
  Status garbage = (*galvo)->ReadPosition().status();
  EXPECT_EQ(garbage.code(), StatusCode::kDeviceError);
  EXPECT_NE(garbage.message().find(device), std::string::npos);
  EXPECT_NE(garbage.message().find("garbage reply to 'POS?'"), std::string::npos) << garbage.message();

  board.fault = Fault::kErrorReply;
  Status error = (*galvo)->MoveToAngles({1, 1});
  EXPECT_EQ(error.code(), StatusCode::kDeviceError);
  EXPECT_NE(error.message().find("error 5 DAC not powered"), std::string::npos) << error.message();

  board.fault = Fault::kNone;  // the link recovers: stale bytes are discarded before each request
  EXPECT_TRUE((*galvo)->ReadPosition().ok());
}

TEST(DacGalvo, MissingPortIsNotFound) {
  auto galvo = OpenDacGalvo(Options("/dev/umbra-no-such-port"));
  EXPECT_EQ(galvo.status().code(), StatusCode::kNotFound);
  EXPECT_NE(galvo.status().message().find("/dev/umbra-no-such-port"), std::string::npos);
}

// An MR-E-2 in either mode; settles on the second status poll.
class FakeOptotune {
 public:
  explicit FakeOptotune(OptotuneMode mode) : mode_(mode) {}
  std::string Handle(const std::string& bytes) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::string out;
    if (mode_ == OptotuneMode::kSimple) {
      framer_.Feed(bytes);
      while (auto line = framer_.Next()) {
        if (*line == "Start") {
          out += "OK\r\n";
          continue;
        }
        auto req = optotune::ParseTextRequest(*line);
        out += req.ok() ? optotune::EncodeTextResponse(Answer(*req)) : "ERROR 1\r\n";
      }
    } else {
      decoder_.Feed(bytes);
      while (true) {
        auto payload = decoder_.Next();
        if (!payload.ok() || !payload->has_value()) break;
        auto req = optotune::DecodeRequest(**payload);
        if (req.ok()) out += optotune::EncodeFrame(optotune::EncodeResponse(Answer(*req)));
      }
      if (garbage) out = "\x01\x02\x03" + out.substr(0, out.size() / 2);
    }
    return out;
  }
  std::atomic<bool> garbage{false};
  std::atomic<uint32_t> fault_bits{0};
  float input[2] = {0, 0};
  float mode_reg[2] = {0, 0};

 private:
  optotune::Response Answer(const optotune::Request& r) {
    optotune::Response out;
    out.command = r.command;
    switch (r.command) {
      case optotune::CommandId::kFirmwareId:
        out.firmware_id = "MRE2-sim-1.0";
        break;
      case optotune::CommandId::kStatus:
        out.status = (++polls_ >= 2 ? optotune::kStatusSettled : 0) | fault_bits;
        break;
      case optotune::CommandId::kSetValue:
        if (r.channel > 1 || (r.reg == optotune::Register::kStaticInput && std::abs(r.value) > 1)) {
          out.error = 3;
          break;
        }
        if (r.reg == optotune::Register::kStaticInput) input[r.channel] = r.value, polls_ = 0;
        if (r.reg == optotune::Register::kControlMode) mode_reg[r.channel] = r.value;
        break;
      case optotune::CommandId::kGetValue:
        out.value = input[r.channel];
        break;
    }
    return out;
  }
  OptotuneMode mode_;
  std::mutex mutex_;
  LineFramer framer_;
  optotune::FrameDecoder decoder_;
  int polls_ = 0;
};

class OptotuneGalvoTest : public ::testing::TestWithParam<OptotuneMode> {};

TEST_P(OptotuneGalvoTest, MovesInClosedLoopAndReadsBack) {
  FakeOptotune mirror(GetParam());
  testing::PtyDevice pty([&](const std::string& b) { return mirror.Handle(b); });
  SerialGalvoOptions o = Options(pty.slave_path());
  o.full_scale_deg = 20.0;
  auto galvo = OpenOptotuneGalvo(o, GetParam());
  ASSERT_TRUE(galvo.ok()) << galvo.status().ToString();
  EXPECT_NE((*galvo)->Describe().find("MRE2-sim-1.0"), std::string::npos);
  EXPECT_EQ(mirror.mode_reg[0], 1.0f);
  EXPECT_EQ(mirror.mode_reg[1], 1.0f);
  ASSERT_TRUE((*galvo)->MoveToAngles({5.0, -10.0}).ok());
  EXPECT_FLOAT_EQ(mirror.input[0], 0.25f);
  EXPECT_FLOAT_EQ(mirror.input[1], -0.5f);
  ASSERT_TRUE((*galvo)->WaitSettled().ok());
  auto pos = (*galvo)->ReadPosition();
  ASSERT_TRUE(pos.ok());
  EXPECT_DOUBLE_EQ(pos->x_deg, 5.0);
  EXPECT_DOUBLE_EQ(pos->y_deg, -10.0);
  EXPECT_EQ((*galvo)->EmitMarker(1).code(), StatusCode::kUnimplemented);

  mirror.fault_bits = optotune::kStatusCoilOverload;
  Status overload = (*galvo)->WaitSettled();
  EXPECT_EQ(overload.code(), StatusCode::kDeviceError);
  EXPECT_NE(overload.message().find("coil overload"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Modes, OptotuneGalvoTest,
                         ::testing::Values(OptotuneMode::kSimple, OptotuneMode::kBinary));

TEST(OptotuneGalvo, GarbageFrameIsADeviceErrorNamingTheDevice) {
  FakeOptotune mirror(OptotuneMode::kBinary);
  testing::PtyDevice pty([&](const std::string& b) { return mirror.Handle(b); });
  auto galvo = OpenOptotuneGalvo(Options(pty.slave_path()), OptotuneMode::kBinary);
  ASSERT_TRUE(galvo.ok());
  mirror.garbage = true;
  Status s = (*galvo)->ReadPosition().status();
  EXPECT_EQ(s.code(), StatusCode::kDeviceError);
  EXPECT_NE(s.message().find("serial:" + pty.slave_path() + " (Optotune MR-E-2"), std::string::npos)
      << s.message();
  EXPECT_NE(s.message().find("garbage reply"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace umbra::drivers
