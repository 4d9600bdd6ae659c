#include "drivers/registry.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include "drivers/device_listing.h"
#include "tests/support/test_support.h"

namespace umbra::drivers {
namespace {

TEST(Registry, OpensTheSimGalvoWithSettingsAndSharesTheBench) {
  DeviceContext ctx;
  ctx.clock = std::make_shared<ManualClock>();
  auto galvo = OpenGalvo("sim,settle_ms=3,limit_deg=12", ctx);
  ASSERT_TRUE(galvo.ok()) << galvo.status().ToString();
  EXPECT_DOUBLE_EQ((*galvo)->limits().x_max_deg, 12.0);
  ASSERT_TRUE((*galvo)->MoveToAngles({1, 1}).ok());
  ASSERT_TRUE((*galvo)->WaitSettled().ok());
  EXPECT_DOUBLE_EQ(ctx.clock->NowSeconds(), 3e-3);
  ASSERT_NE(ctx.bench, nullptr);
  EXPECT_TRUE(ctx.bench->beam().on);
}

TEST(Registry, ErrorsNameTheConnectionAndTheChoices) {
  DeviceContext ctx;
  auto unknown = OpenGalvo("gpib:5", ctx);
  EXPECT_NE(unknown.status().message().find("no galvo backend 'gpib' (known: sim, serial)"),
            std::string::npos)
      << unknown.status().message();
  auto no_protocol = OpenGalvo("serial:/dev/ttyUSB7", ctx);
  EXPECT_NE(no_protocol.status().message().find("say which protocol=... (udac, optotune)"),
            std::string::npos);
  auto bad_protocol = OpenGalvo("serial:/dev/ttyUSB7?protocol=modbus", ctx);
  EXPECT_NE(bad_protocol.status().message().find("unknown protocol 'modbus'"), std::string::npos);
  auto bad_setting = OpenGalvo("sim,settle=1", ctx);
  EXPECT_NE(
      bad_setting.status().message().find("unknown setting 'settle' (known: settle_ms, limit_deg, role)"),
      std::string::npos)
      << bad_setting.status().message();
  auto bad_value = OpenGalvo("serial:/dev/ttyUSB7?protocol=optotune&mode=turbo", ctx);
  EXPECT_NE(bad_value.status().message().find("'turbo' is not one of simple, binary"), std::string::npos);
  auto missing_port = OpenGalvo("serial:/dev/umbra-none?protocol=udac", ctx);
  EXPECT_EQ(missing_port.status().code(), StatusCode::kNotFound);
  auto bad_usb = OpenTagger("usb:0e0d", ctx);
  EXPECT_NE(bad_usb.status().message().find("expected VID:PID"), std::string::npos);
  auto no_lib = OpenTagger("picoquant:mhlib?lib=/nonexistent/libmhlib.so", ctx);
  EXPECT_EQ(no_lib.status().code(), StatusCode::kNotFound);
  auto bad_family = OpenTagger("picoquant:xxlib", ctx);
  EXPECT_NE(bad_family.status().message().find("expected mhlib, hhlib or phlib"), std::string::npos);
}

TEST(Registry, EveryBackendDescribesItsSettingsAsValidData) {
  for (const Backend& b : Backends()) {
    EXPECT_FALSE(b.summary.empty()) << b.scheme;
    EXPECT_TRUE(b.kind == DeviceKind::kGalvo ? bool(b.open_galvo) : bool(b.open_tagger)) << b.scheme;
    // Every default passes the backend's own checks; the example parses and selects this backend.
    auto defaults = ResolveSettings(b.scheme, b.capabilities, {});
    EXPECT_TRUE(defaults.ok()) << b.scheme << ": " << defaults.status().ToString();
    auto example = ParseConnectionString(b.example);
    ASSERT_TRUE(example.ok()) << b.example;
    auto chosen = FindBackend(b.kind, *example);
    ASSERT_TRUE(chosen.ok()) << b.example;
    EXPECT_EQ(*chosen, &b) << b.example;
  }
}

TEST(DeviceListing, ListsSimAlwaysAndProbedDevicesByName) {
  MachineScan scan;
  scan.serial_ports = {{"/dev/ttyACM0", "Teensy USB Serial", 0x16c0, 0x0483, "123"}};
  scan.usb_devices = {{0x0e0d, 0x0013, 1, 4, "1052684", "PicoQuant MultiHarp 150/160"},
                      {0x0e0d, 0x0003, 1, 5, "", "PicoQuant PicoHarp 300"}};
  scan.picoquant_libraries = {{"mhlib", "/opt/picoquant/mhlib/libmhlib.so"}, {"hhlib", ""}, {"phlib", ""}};
  const nlohmann::json j = DevicesToJson(scan);
  const auto& devices = j["devices"];
  ASSERT_EQ(devices.size(), 5u);
  EXPECT_EQ(devices[0]["connection"], "sim");
  EXPECT_EQ(devices[1]["kind"], "tagger");
  EXPECT_EQ(devices[2]["connection"], "serial:/dev/ttyACM0?protocol=udac|optotune");
  EXPECT_NE(devices[2]["description"].get<std::string>().find("0x16c0:0x0483"), std::string::npos);
  EXPECT_EQ(devices[3]["connection"], "picoquant:mhlib?device=0");
  EXPECT_NE(devices[3]["description"].get<std::string>().find("MultiHarp"), std::string::npos);
  EXPECT_EQ(devices[4]["connection"], "picoquant:phlib?device=0");
  scan.usb_devices.push_back({0x1209, 0x0001, 2, 3, "", ""});
  const nlohmann::json all = DevicesToJson(scan, /*all_usb=*/true);
  ASSERT_EQ(all["devices"].size(), 6u);
  EXPECT_EQ(all["devices"][5]["connection"], "usb:0x1209:0x0001");
  EXPECT_EQ(DevicesToJson(scan)["devices"].size(), 5u);
  EXPECT_EQ(j["picoquant_libraries"]["mhlib"], "/opt/picoquant/mhlib/libmhlib.so");
  EXPECT_TRUE(j["picoquant_libraries"]["hhlib"].is_null());
  // Capabilities come from the registry's data for every backend.
  ASSERT_EQ(j["backends"].size(), Backends().size());
  for (const auto& b : j["backends"]) EXPECT_FALSE(b["capabilities"].empty()) << b.dump();
  const auto& sim = j["backends"][0];
  EXPECT_EQ(sim["capabilities"][0]["key"], "settle_ms");
  EXPECT_EQ(sim["capabilities"][0]["unit"], "ms");
  EXPECT_EQ(sim["capabilities"][0]["default"], "1");
}

TEST(DevicesCommand, PrintsJsonWithSimAndCapabilities) {
  auto r = umbra::testing::RunUmbra({"devices", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["devices"][0]["connection"], "sim");
  EXPECT_FALSE(j["backends"].empty());
  auto human = umbra::testing::RunUmbra({"devices", "--capabilities"});
  ASSERT_EQ(human.exit_code, 0);
  EXPECT_NE(human.out.find("settle_ms"), std::string::npos);
}

}  // namespace
}  // namespace umbra::drivers
