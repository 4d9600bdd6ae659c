#include "drivers/connection_string.h"

#include <gtest/gtest.h>

#include "drivers/capability.h"

namespace umbra::drivers {
namespace {

TEST(ConnectionString, ParsesEveryDesignForm) {
  auto sim = ParseConnectionString("sim");
  ASSERT_TRUE(sim.ok());
  EXPECT_EQ(sim->scheme, "sim");
  EXPECT_TRUE(sim->params.empty());

  auto galvo = ParseConnectionString("sim,settle_ms=2.5");
  ASSERT_TRUE(galvo.ok()) << galvo.status().ToString();
  EXPECT_EQ(galvo->params.at("settle_ms"), "2.5");

  auto tagger = ParseConnectionString("sim:scene=builtin:T,seed=7,speed=max");
  ASSERT_TRUE(tagger.ok());
  EXPECT_EQ(tagger->params.at("scene"), "builtin:T");
  EXPECT_EQ(tagger->params.at("seed"), "7");
  EXPECT_EQ(tagger->params.at("speed"), "max");

  auto serial = ParseConnectionString("serial:/dev/ttyUSB0?baud=115200&protocol=optotune");
  ASSERT_TRUE(serial.ok());
  EXPECT_EQ(serial->scheme, "serial");
  EXPECT_EQ(serial->target, "/dev/ttyUSB0");
  EXPECT_EQ(serial->params.at("baud"), "115200");
  EXPECT_EQ(serial->params.at("protocol"), "optotune");

  auto usb = ParseConnectionString("usb:0x0e0d:0x0013:1052684");
  ASSERT_TRUE(usb.ok());
  EXPECT_EQ(usb->target, "0x0e0d:0x0013:1052684");

  auto pq = ParseConnectionString("picoquant:mhlib?device=0");
  ASSERT_TRUE(pq.ok());
  EXPECT_EQ(pq->target, "mhlib");
  EXPECT_EQ(pq->params.at("device"), "0");
}

TEST(ConnectionString, RejectsMalformedStringsWithClearMessages) {
  struct Case {
    const char* text;
    const char* message_part;
  } cases[] = {
      {"", "empty"},
      {"serial:", "nothing after ':'"},
      {"serial:?baud=1", "missing the port path"},
      {"serial:/dev/ttyS0?", "nothing after '?'"},
      {"serial:/dev/ttyS0?baud", "has no value"},
      {"serial:/dev/ttyS0?baud=1&baud=2", "given twice"},
      {"sim,=3", "has no key"},
      {"sim,seed=1,,", "empty setting"},
      {":x", "missing the scheme"},
      {"usb,0x1:0x2", "expected ':'"},
  };
  for (const Case& c : cases) {
    auto r = ParseConnectionString(c.text);
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find(c.message_part), std::string::npos) << r.status().message();
  }
}

TEST(Capability, ResolvesDefaultsAndChecksTypesAndRanges) {
  const std::vector<Capability> caps = {
      {"baud", SettingType::kInt, "Bd", 300, 4e6, "115200", {}, "baud rate"},
      {"settle_ms", SettingType::kDouble, "ms", 0, 1000, "1", {}, "settling time"},
      {"protocol", SettingType::kChoice, "", 0, -1, "", {"udac", "optotune"}, "protocol"},
      {"checksum", SettingType::kBool, "", 0, -1, "false", {}, "checksums"},
  };
  auto s = ResolveSettings("dev", caps, {{"protocol", "udac"}, {"checksum", "on"}});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->integer("baud"), 115200);
  EXPECT_DOUBLE_EQ(s->number("settle_ms"), 1.0);
  EXPECT_EQ(s->text("protocol"), "udac");
  EXPECT_TRUE(s->flag("checksum"));

  auto unknown = ResolveSettings("dev", caps, {{"bauds", "9600"}});
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("unknown setting 'bauds' (known: baud, settle_ms"),
            std::string::npos);
  auto type = ResolveSettings("dev", caps, {{"baud", "fast"}});
  EXPECT_NE(type.status().message().find("dev: setting 'baud': expected an integer, got 'fast'"),
            std::string::npos);
  auto range = ResolveSettings("dev", caps, {{"settle_ms", "5000"}});
  EXPECT_NE(range.status().message().find("outside [0, 1000] ms"), std::string::npos);
  auto choice = ResolveSettings("dev", caps, {{"protocol", "modbus"}});
  EXPECT_NE(choice.status().message().find("'modbus' is not one of udac, optotune"), std::string::npos);
  auto hex = ResolveSettings("dev", caps, {{"baud", "0x2580"}});
  ASSERT_TRUE(hex.ok());
  EXPECT_EQ(hex->integer("baud"), 9600);
}

}  // namespace
}  // namespace umbra::drivers
