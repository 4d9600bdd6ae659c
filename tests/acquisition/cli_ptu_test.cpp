// `umbra info FILE.ptu` and `umbra convert FILE.ptu OUT.h5 --plan PLAN.json`, end to end.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "acquisition/scan_plan.h"
#include "core/capture_io.h"
#include "tests/acquisition/ptu_test_util.h"
#include "tests/support/test_support.h"

namespace umbra::acquisition {
namespace {

using umbra::testing::RunUmbra;
using umbra::testing::SharedDataPath;
using umbra::testing::TempDir;

TEST(UmbraInfoPtu, JsonHasTheDesignKeys) {
  UMBRA_REQUIRE_SHARED_DATA("picoquant/picoharp300_t2.ptu");
  const auto r = RunUmbra({"info", "--json", SharedDataPath("picoquant/picoharp300_t2.ptu")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["record_type"], "0x00010203");
  EXPECT_EQ(j["records"], 929254);
  EXPECT_EQ(j["photons"], 920177);
  EXPECT_EQ(j["markers"], 0);
  EXPECT_EQ(j["overflows"], 9077);
  EXPECT_DOUBLE_EQ(j["global_resolution_s"].get<double>(), 4e-12);
  EXPECT_DOUBLE_EQ(j["resolution_s"].get<double>(), 4.000000000000001e-12);
  EXPECT_DOUBLE_EQ(j["sync_rate_hz"].get<double>(), 70198);
  EXPECT_EQ(j["channels"], nlohmann::json({{"0", 531477}, {"1", 388700}}));
  EXPECT_NEAR(j["last_photon_time_ps"].get<double>(), 7650390672756.0, 1.0);
}

TEST(UmbraInfoPtu, BadFileExitsOneWithTheOffset) {
  TempDir dir;
  const auto f = *tttr::FindRecordFormat(tttr::kGenericT3);
  auto records = testing::Encode(f, {testing::Photon(5, 1, 2), testing::Photon(9, 1, 3)});
  records.push_back(0x80000000u | (30u << 25));  // an undefined special code
  testing::WriteTestPtu(dir.file("bad.ptu"), tttr::kGenericT3, records);
  const auto r = RunUmbra({"info", dir.file("bad.ptu")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad.ptu: byte "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("record 2"), std::string::npos) << r.err;
}

TEST(UmbraConvertPtu, MarkerScanWithPlan) {
  TempDir dir;
  const auto f = *tttr::FindRecordFormat(tttr::kHydraHarpV2T3);
  umbra::testing::WriteTextFile(dir.file("plan.json"),
                                R"({"mode": "confocal", "grid": [2, 2], "wall_size_m": 0.5,
      "order": "serpentine", "dwell_s": 0.001, "bins": 16, "bin_width_ps": 128, "points_from": "marker"})");
  const auto plan = ReadScanPlan(dir.file("plan.json"));
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  const auto order = MeasurementOrder(*plan);
  std::vector<tttr::Event> ev;
  std::uint64_t t = 10;
  for (size_t step = 0; step < order.size(); ++step) {
    ev.push_back(testing::Marker(t, 1));
    // measurement m: 10 photons at dtime 2m (64 ps units) -> bin m (128 ps bins)
    for (int k = 0; k < 10; ++k)
      ev.push_back(testing::Photon(t += 2000, 1, static_cast<std::uint16_t>(2 * order[step])));
  }
  testing::WriteTestPtu(dir.file("scan.ptu"), tttr::kHydraHarpV2T3, testing::Encode(f, ev));
  const auto r =
      RunUmbra({"convert", dir.file("scan.ptu"), dir.file("scan.h5"), "--plan", dir.file("plan.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto c = ReadCapture(dir.file("scan.h5"));
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  ASSERT_EQ(c->num_measurements(), 4);
  ASSERT_EQ(c->time.bins, 16);
  ASSERT_TRUE(c->has_raw_counts());
  for (int m = 0; m < 4; ++m) EXPECT_EQ(c->raw_counts[static_cast<size_t>(m * 16 + m)], 10u) << m;
  // A plan with a bad field: exit 1 naming the field, no output file.
  umbra::testing::WriteTextFile(dir.file("bad.json"),
                                R"({"mode": "confocal", "grid": [2, 2], "wall_size_m": 0.5,
      "dwell_s": 0.001, "bins": 0, "bin_width_ps": 128})");
  const auto bad =
      RunUmbra({"convert", dir.file("scan.ptu"), dir.file("out2.h5"), "--plan", dir.file("bad.json")});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("field 'bins'"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("out2.h5")));
}

}  // namespace
}  // namespace umbra::acquisition
