// The serial drivers' reply loop on a manual clock: replies assembled across reads, the deadline on the
// injected clock, silence, garbage, and no read ever asked to wait 0 ms (libserialport: forever).
#include "drivers/serial/read_until_deadline.h"

#include <gtest/gtest.h>

#include <deque>
#include <vector>

#include "drivers/serial/line_framer.h"

namespace umbra::drivers {
namespace {

// A port that delivers `chunks` one per read, each after `delay_s` of the manual clock; then silence.
struct ScriptedPort {
  ManualClock* clock;
  std::deque<std::string> chunks;
  double delay_s = 0.0;
  std::vector<int> asked_ms{};
  Result<std::string> Read(int timeout_ms) {
    asked_ms.push_back(timeout_ms);
    if (chunks.empty()) {
      clock->Advance(timeout_ms * 1e-3);
      return std::string();
    }
    clock->Advance(delay_s);
    std::string c = chunks.front();
    chunks.pop_front();
    return c;
  }
};

ReplyReader LineReader(ScriptedPort& port, LineFramer& framer) {
  return {
      [&](int ms) { return port.Read(ms); }, [&](std::string_view b) { framer.Feed(b); },
      [&]() -> Result<std::optional<std::string>> {
        std::optional<std::string> line = framer.Next();
        if (line && framer.overflow()) return DeviceError("garbage");
        return line;
      },
      [&]() -> Status { return framer.pending() ? DeviceError("incomplete") : TimeoutError("no reply"); }};
}

TEST(ReadUntilDeadline, JoinsAReplySplitAcrossReadsAndAsksForTheTimeLeft) {
  ManualClock clock(5.0);
  ScriptedPort port{&clock, {"PO", "S 1.0", " 2.0\nextra"}, 0.030};
  LineFramer framer;
  Result<std::string> reply = ReadUntilDeadline(clock, 100, LineReader(port, framer));
  ASSERT_TRUE(reply.ok()) << reply.status().ToString();
  EXPECT_EQ(*reply, "POS 1.0 2.0");
  EXPECT_EQ(port.asked_ms, (std::vector<int>{100, 70, 40}));
  EXPECT_EQ(framer.pending(), 5u);  // "extra" stays for the next reply
}

TEST(ReadUntilDeadline, TheInjectedClockDecidesTheDeadlineWhileBytesTrickle) {
  ManualClock clock;
  ScriptedPort port{&clock, {"a", "b", "c", "d", "e"}, 0.040};
  LineFramer framer;
  Result<std::string> reply = ReadUntilDeadline(clock, 100, LineReader(port, framer));
  EXPECT_EQ(reply.status().code(), StatusCode::kDeviceError);
  EXPECT_EQ(reply.status().message(), "incomplete");
  // 100, 60, 20 ms left; after 120 ms of clock time no read is started (none is asked for 0 ms).
  EXPECT_EQ(port.asked_ms, (std::vector<int>{100, 60, 20}));
}

TEST(ReadUntilDeadline, SilenceIsLateEvenOnAClockThatStandsStill) {
  ManualClock clock;
  LineFramer framer;
  int reads = 0;
  ReplyReader reader = {[&](int) -> Result<std::string> { return ++reads, std::string(); },
                        [&](std::string_view b) { framer.Feed(b); },
                        [&]() -> Result<std::optional<std::string>> { return framer.Next(); },
                        [&]() -> Status { return TimeoutError("no reply"); }};
  Result<std::string> reply = ReadUntilDeadline(clock, 200, reader);
  EXPECT_EQ(reply.status().code(), StatusCode::kTimeout);
  EXPECT_EQ(reads, 1);
}

TEST(ReadUntilDeadline, DecoderAndReadErrorsStopTheLoop) {
  ManualClock clock;
  ScriptedPort port{&clock, {std::string(300, 'x') + "\n"}, 0.001};
  LineFramer framer(128);
  EXPECT_EQ(ReadUntilDeadline(clock, 100, LineReader(port, framer)).status().message(), "garbage");
  ReplyReader failing = LineReader(port, framer);
  failing.read = [](int) -> Result<std::string> { return IoError("port unplugged"); };
  EXPECT_EQ(ReadUntilDeadline(clock, 100, failing).status().code(), StatusCode::kIoError);
}

}  // namespace
}  // namespace umbra::drivers
