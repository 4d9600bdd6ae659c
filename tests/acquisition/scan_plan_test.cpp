// Scan plans: JSON keys of DESIGN.md section 6, field-named errors, scan order, geometry; a PTU + plan
// histogrammed into a Capture; PHU histogram files.
#include <gtest/gtest.h>

#include <random>

#include "acquisition/phu_file.h"
#include "acquisition/ptu_capture.h"
#include "acquisition/scan_plan.h"
#include "tests/acquisition/ptu_test_util.h"
#include "tests/support/test_support.h"

namespace umbra::acquisition {
namespace {

using umbra::testing::TempDir;
using umbra::testing::WriteTextFile;

const char* kPlan = R"({"mode": "confocal", "grid": [3, 2], "wall_size_m": 0.6, "order": "serpentine",
                        "dwell_s": 0.01, "bins": 64, "bin_width_ps": 128})";

TEST(ScanPlan, ReadsTheDesignKeys) {
  TempDir dir;
  WriteTextFile(dir.file("plan.json"), kPlan);
  const auto plan = ReadScanPlan(dir.file("plan.json"));
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  EXPECT_EQ(plan->mode, ScanMode::kConfocal);
  EXPECT_EQ(plan->grid, (GridSize{3, 2}));
  EXPECT_DOUBLE_EQ(plan->wall_size_m, 0.6);
  EXPECT_EQ(plan->order, ScanOrder::kSerpentine);
  EXPECT_DOUBLE_EQ(*plan->dwell_s, 0.01);
  EXPECT_EQ(plan->bins, 64);
  EXPECT_DOUBLE_EQ(plan->bin_width_ps, 128);
  EXPECT_EQ(plan->repeats, 1);
  EXPECT_EQ(plan->num_steps(), 6);
  // Through ToJson and back.
  const auto again = ParseScanPlan(plan->ToJson(), "again");
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->ToJson(), plan->ToJson());
}

TEST(ScanPlan, ErrorsNameTheField) {
  auto error = [](const std::string& text) {
    const auto j = nlohmann::json::parse(text);
    const auto p = ParseScanPlan(j, "p.json");
    return p.ok() ? std::string() : p.status().message();
  };
  const std::string base = R"("grid": [4, 4], "wall_size_m": 1, "bins": 10, "bin_width_ps": 4)";
  EXPECT_NE(error(R"({"mode": "sideways", )" + base + R"(, "dwell_s": 1})").find("p.json: field 'mode'"),
            std::string::npos);
  EXPECT_NE(error(R"({"mode": "confocal", )" + base + "}").find("field 'dwell_s': give exactly one"),
            std::string::npos);
  EXPECT_NE(
      error(
          R"({"mode": "confocal", "grid": [4], "wall_size_m": 1, "bins": 10, "bin_width_ps": 4, "dwell_s": 1})")
          .find("field 'grid'"),
      std::string::npos);
  EXPECT_NE(error(R"({"mode": "confocal", )" + base + R"(, "dwell_s": -1})")
                .find("field 'dwell_s': must be positive"),
            std::string::npos);
  EXPECT_NE(error(R"({"mode": "confocal", )" + base + R"(, "dwell_s": 1, "laser_grid": [2, 2]})")
                .find("field 'laser_grid'"),
            std::string::npos);
  EXPECT_NE(error(R"({"mode": "confocal", )" + base + R"(, "dwell_s": 1, "colour": 3})")
                .find("field 'colour': unknown key"),
            std::string::npos);
  EXPECT_NE(error(R"({"mode": "confocal", )" + base +
                  R"(, "dwell_s": 1, "region_of_interest": {"x": [2, 9], "y": [0, 1]}})")
                .find("field 'region_of_interest.x'"),
            std::string::npos);
  EXPECT_NE(error(R"({"mode": "confocal", )" + base + R"(, "photons_per_point": 5, "points_from": "dwell"})")
                .find("field 'points_from'"),
            std::string::npos);
  EXPECT_NE(
      error(R"({"mode": "confocal", "grid": [4, 4], "wall_size_m": 1, "bin_width_ps": 4, "dwell_s": 1})")
          .find("field 'bins': missing"),
      std::string::npos);
  TempDir dir;
  WriteTextFile(dir.file("bad.json"), "{ not json");
  EXPECT_NE(ReadScanPlan(dir.file("bad.json")).status().message().find("not valid JSON"), std::string::npos);
  EXPECT_EQ(ReadScanPlan(dir.file("none.json")).status().code(), StatusCode::kNotFound);
}

ScanPlan Plan(const std::string& extra) {
  const auto j = nlohmann::json::parse(
      R"({"mode": "confocal", "grid": [3, 2], "wall_size_m": 0.6, "dwell_s": 0.01, "bins": 8, "bin_width_ps": 64)" +
      extra + "}");
  auto p = ParseScanPlan(j, "plan");
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  return *p;
}

TEST(ScanPlan, MeasurementOrder) {
  // Grid indices are x-major (ix * ny + iy); the fast axis is x.
  EXPECT_EQ(MeasurementOrder(Plan(R"(, "order": "raster")")), (std::vector<std::int32_t>{0, 2, 4, 1, 3, 5}));
  EXPECT_EQ(MeasurementOrder(Plan(R"(, "order": "serpentine")")),
            (std::vector<std::int32_t>{0, 2, 4, 5, 3, 1}));
  EXPECT_EQ(MeasurementOrder(Plan(R"(, "order": "raster", "repeats": 2)")),
            (std::vector<std::int32_t>{0, 2, 4, 1, 3, 5, 0, 2, 4, 1, 3, 5}));
  // Region of interest: x 1..2, y 1 -> a 2 x 1 grid.
  const ScanPlan roi = Plan(R"(, "order": "raster", "region_of_interest": {"x": [1, 2], "y": [1, 1]})");
  EXPECT_EQ(MeasurementOrder(roi), (std::vector<std::int32_t>{0, 1}));
  const auto g = ScanPlanGeometry(roi);
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  ASSERT_EQ(g->num_measurements(), 2);
  EXPECT_NEAR(g->sensor_points[0].x(), 0.0, 1e-12);  // cell 1 of 3 over 0.6 m
  EXPECT_NEAR(g->sensor_points[1].x(), 0.2, 1e-12);
  EXPECT_NEAR(g->sensor_points[0].y(), 0.15, 1e-12);
  // Non-confocal with a laser grid: lasers outer, sensors inner.
  const auto j = nlohmann::json::parse(R"({"mode": "nonconfocal", "grid": [2, 1], "laser_grid": [2, 1],
      "wall_size_m": 1, "photons_per_point": 100, "bins": 8, "bin_width_ps": 64, "order": "raster"})");
  const auto nc = ParseScanPlan(j, "nc");
  ASSERT_TRUE(nc.ok()) << nc.status().ToString();
  EXPECT_EQ(MeasurementOrder(*nc), (std::vector<std::int32_t>{0, 1, 2, 3}));
  const auto ng = ScanPlanGeometry(*nc);
  ASSERT_TRUE(ng.ok());
  EXPECT_EQ(ng->layout, ScanLayout::kLaserSensorGrids);
  EXPECT_EQ(ng->num_measurements(), 4);
  // Confocal geometry: cell centres per DESIGN.md section 6.
  const auto cg = ScanPlanGeometry(Plan(""));
  ASSERT_TRUE(cg.ok());
  EXPECT_NEAR(cg->sensor_points[0].x(), -0.2, 1e-12);
  EXPECT_NEAR(cg->sensor_points[0].y(), -0.15, 1e-12);
}

// The capture of a 3 x 2 test scan: 6 measurements of 8 bins acquired in `order`, measurement m holding
// m + 1 photons in bin m and none elsewhere.
void ExpectDiagonalScan(const Capture& c, const std::vector<int>& order) {
  EXPECT_EQ(c.num_measurements(), 6);
  EXPECT_EQ(c.time.bins, 8);
  EXPECT_EQ(c.acquisition_order, order);
  for (int m = 0; m < 6; ++m)
    for (int b = 0; b < 8; ++b)
      EXPECT_EQ(c.raw_counts[m * 8 + b], b == m ? static_cast<std::uint32_t>(m + 1) : 0u) << m << " " << b;
}

// A confocal 3 x 2 serpentine scan recorded as a T3 stream with a marker per point: measurement m gets
// m + 1 photons in bin m.
TEST(PtuCapture, MarkerScanIntoCaptureRawCounts) {
  const auto f = *tttr::FindRecordFormat(tttr::kHydraHarpV2T3);
  const ScanPlan plan = Plan(R"(, "order": "serpentine", "points_from": "marker", "channel": 1)");
  const auto order = MeasurementOrder(plan);
  std::vector<tttr::Event> ev;
  std::uint64_t t = 100;
  for (size_t step = 0; step < order.size(); ++step) {
    ev.push_back(testing::Marker(t, 1));
    const int m = order[step];
    for (int k = 0; k <= m; ++k) ev.push_back(testing::Photon(t += 900, 1, static_cast<std::uint16_t>(m)));
    ev.push_back(testing::Photon(t += 900, 2, 3));  // another channel: not in the capture
  }
  TempDir dir;
  testing::WriteTestPtu(dir.file("scan.ptu"), tttr::kHydraHarpV2T3, testing::Encode(f, ev));
  PtuCaptureOptions o;
  o.plan = plan;
  const auto c = HistogramPtu(dir.file("scan.ptu"), o);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  ExpectDiagonalScan(*c, order);
  EXPECT_DOUBLE_EQ(c->time.bin_width_s, 64e-12);
  for (int m = 0; m < 6; ++m) EXPECT_FLOAT_EQ(c->histogram(m)[m], static_cast<float>(m + 1));
  EXPECT_EQ(c->provenance["points_recorded"], 6);
  EXPECT_EQ(c->provenance["record_type"], "0x01010304");
  // Without a plan: one measurement, all channels summed, every dtime value a bin.
  const auto whole = HistogramPtu(dir.file("scan.ptu"), {});
  ASSERT_TRUE(whole.ok()) << whole.status().ToString();
  EXPECT_EQ(whole->num_measurements(), 1);
  EXPECT_EQ(whole->time.bins, 32768);
  EXPECT_EQ(whole->raw_counts[3], 6u + 4u);
}

TEST(PtuCapture, RealT2FileHistogramsAgainstChannelZero) {
  UMBRA_REQUIRE_SHARED_DATA("picoquant/picoharp300_t2.ptu");
  PtuCaptureOptions o;
  o.bins = 1000;
  o.bin_width_ps = 1000;  // 1 ns bins over 1 us
  const auto c = HistogramPtu(umbra::testing::SharedDataPath("picoquant/picoharp300_t2.ptu"), o);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  std::uint64_t total = 0;
  for (std::uint32_t v : c->raw_counts) total += v;
  EXPECT_GT(total, 0u);
  EXPECT_LE(total, 388700u);  // at most every channel-1 photon
  EXPECT_EQ(c->provenance["photons_counted"], total);
}

// A confocal 3 x 2 serpentine scan recorded as a HydraHarp T2 stream (1 ps tags, sync = channel 0) with a
// marker per point: measurement m gets m + 1 photons 64 m .. 64 m + 10 ps after their sync.
TEST(PtuCapture, T2MarkerScanIntoCaptureRawCounts) {
  const auto f = *tttr::FindRecordFormat(tttr::kHydraHarpV2T2);
  const ScanPlan plan = Plan(R"(, "order": "serpentine", "points_from": "marker")");
  const auto order = MeasurementOrder(plan);
  std::vector<tttr::Event> ev;
  std::uint64_t t = 1000;
  ev.push_back(testing::Sync(t));
  ev.push_back(testing::Photon(t + 5, 1));  // before the first marker: no point
  for (size_t step = 0; step < order.size(); ++step) {
    ev.push_back(testing::Marker(t += 100000, 1));
    const int m = order[step];
    for (int k = 0; k <= m; ++k) {
      ev.push_back(testing::Sync(t += 20000000));  // 20 us: crosses the 2^25 ps wrap now and then
      ev.push_back(testing::Photon(t + 64 * m + 10 * (k % 2), 1));
    }
  }
  TempDir dir;
  testing::WriteTestPtu(dir.file("scan.ptu"), tttr::kHydraHarpV2T2, testing::Encode(f, ev), 1e-12, 1e-12);
  PtuCaptureOptions o;
  o.plan = plan;
  const auto c = HistogramPtu(dir.file("scan.ptu"), o);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  ExpectDiagonalScan(*c, order);
  EXPECT_EQ(c->provenance["points_recorded"], 6);
  EXPECT_EQ(c->provenance["photons_unassigned"], 1);
  // Photon-count points on the same stream (markers ignored): 22 photons, 3 per point, 6 points.
  auto photons =
      ParseScanPlan(nlohmann::json::parse(R"({"mode": "confocal", "grid": [3, 2], "wall_size_m": 0.6,
      "photons_per_point": 3, "points_from": "photons", "bins": 8, "bin_width_ps": 64, "order": "raster"})"),
                    "plan");
  ASSERT_TRUE(photons.ok()) << photons.status().ToString();
  o.plan = *photons;
  const auto by_photons = HistogramPtu(dir.file("scan.ptu"), o);
  ASSERT_TRUE(by_photons.ok()) << by_photons.status().ToString();
  std::uint64_t first = 0, total = 0;
  for (int b = 0; b < 8; ++b) first += by_photons->raw_counts[b];
  for (std::uint32_t v : by_photons->raw_counts) total += v;
  EXPECT_EQ(first, 3u);
  EXPECT_EQ(total, 18u);
  EXPECT_EQ(by_photons->provenance["photons_unassigned"], 4);
}

// The real PicoHarp T2 recording (7.65 s) split into 6 points of 1.3 s: the points' histograms add up to
// the histogram of the whole file, and every point has photons.
TEST(PtuCapture, RealT2FileWithADwellPlanSumsToTheWholeFile) {
  UMBRA_REQUIRE_SHARED_DATA("picoquant/picoharp300_t2.ptu");
  const std::string path = umbra::testing::SharedDataPath("picoquant/picoharp300_t2.ptu");
  PtuCaptureOptions whole;
  whole.bins = 1000;
  whole.bin_width_ps = 1000;
  const auto w = HistogramPtu(path, whole);
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  PtuCaptureOptions o;
  const auto j = nlohmann::json::parse(R"({"mode": "confocal", "grid": [3, 2], "wall_size_m": 0.6,
      "dwell_s": 1.3, "points_from": "dwell", "bins": 1000, "bin_width_ps": 1000, "order": "raster"})");
  auto plan = ParseScanPlan(j, "plan");
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  o.plan = *plan;
  const auto c = HistogramPtu(path, o);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  ASSERT_EQ(c->num_measurements(), 6);
  EXPECT_EQ(c->provenance["points_recorded"], 6);
  EXPECT_EQ(c->provenance["photons_unassigned"], 0);
  std::vector<std::uint32_t> sum(1000, 0);
  for (int m = 0; m < 6; ++m) {
    std::uint64_t in_point = 0;
    for (int b = 0; b < 1000; ++b) {
      sum[b] += c->raw_counts[m * 1000 + b];
      in_point += c->raw_counts[m * 1000 + b];
    }
    EXPECT_GT(in_point, 1000u) << "point " << m;
  }
  EXPECT_EQ(sum, w->raw_counts);
}

TEST(Phu, WriteReadAndBadOffsets) {
  TempDir dir;
  std::vector<PhuCurve> curves(2);
  curves[0].resolution_s = 4e-12;
  curves[0].counts = {1, 2, 3, 4, 5};
  curves[1].index = 1;
  curves[1].resolution_s = 8e-12;
  curves[1].counts = {9, 8, 7};
  TaggedHeader h;
  h.tags = {Tag::AnsiString("File_Comment", "histograms")};
  ASSERT_TRUE(WritePhu(dir.file("h.phu"), h, curves).ok());
  const auto back = ReadPhu(dir.file("h.phu"));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->curves.size(), 2u);
  EXPECT_EQ(back->curves[0].counts, curves[0].counts);
  EXPECT_EQ(back->curves[1].counts, curves[1].counts);
  EXPECT_DOUBLE_EQ(back->curves[1].resolution_s, 8e-12);
  EXPECT_EQ(back->header.magic, "PQHISTO");
  // A curve whose bins run past the end of the file.
  TaggedHeader liar;
  liar.magic = kPhuMagic;
  liar.tags = {Tag::Int("HistoResult_NumberOfCurves", 1), Tag::Int("HistResDscr_DataOffset", 10, 0),
               Tag::Int("HistResDscr_HistogramBins", 1000000, 0),
               Tag::Float("HistResDscr_MDescResolution", 1e-12, 0)};
  const std::string bytes = *SerializeTaggedHeader(liar);
  umbra::testing::WriteTextFile(dir.file("liar.phu"), bytes);
  const auto bad = ReadPhu(dir.file("liar.phu"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("liar.phu: byte 10: curve 0 (1000000 bins) runs past the end"),
            std::string::npos)
      << bad.status().message();
  // A PTU is not a PHU.
  testing::WriteTestPtu(dir.file("x.ptu"), tttr::kGenericT3, {});
  EXPECT_NE(ReadPhu(dir.file("x.ptu")).status().message().find("not a PHU"), std::string::npos);
}

// Issue 18: a seeded corpus of mutations of a plan (characters flipped, numbers made huge, negative, NaN-like
// or fractional, the text cut short) is read or refused with one line naming the file, and whatever is
// accepted passes Validate, so no plan that could run unbounded gets through.
TEST(ScanPlan, MutatedPlansAreReadOrRefusedWithOneLine) {
  TempDir dir;
  const std::string seed =
      R"({"mode": "nonconfocal", "grid": [3, 2], "laser_grid": [2, 2], "wall_size_m": 0.6,
      "order": "serpentine", "dwell_s": 0.01, "bins": 64, "bin_width_ps": 128, "repeats": 3, "channel": 1,
      "window_start_ps": 100, "region_of_interest": {"x": [0, 1], "y": [0, 1]}})";
  static const char* kNumbers[] = {"1e300", "-1", "0", "2147483648", "1e-300", "0.5", "nan", "9999999999"};
  std::mt19937_64 rng(18);
  int refused = 0;
  for (int i = 0; i < 500; ++i) {
    std::string text = seed;
    for (int k = 0; k < 1 + static_cast<int>(rng() % 3) && !text.empty(); ++k) {
      const size_t at = rng() % text.size();
      switch (rng() % 3) {
        case 0:
          text[at] = static_cast<char>(32 + rng() % 95);
          break;
        case 1: {  // replace the number starting at or after `at`
          const size_t from = text.find_first_of("0123456789", at);
          if (from == std::string::npos) break;
          const size_t to = text.find_first_not_of("0123456789.e-", from);
          text.replace(from, to - from, kNumbers[rng() % 8]);
          break;
        }
        default:
          text.resize(at);
      }
    }
    WriteTextFile(dir.file("plan.json"), text);
    auto plan = ReadScanPlan(dir.file("plan.json"));
    if (plan.ok()) {
      EXPECT_TRUE(plan->Validate().ok()) << text;
      continue;
    }
    ++refused;
    EXPECT_NE(plan.status().message().find("plan.json"), std::string::npos) << plan.status().message();
    EXPECT_EQ(plan.status().message().find('\n'), std::string::npos) << plan.status().message();
  }
  EXPECT_GT(refused, 100);
}

}  // namespace
}  // namespace umbra::acquisition
