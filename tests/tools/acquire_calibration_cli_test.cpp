// `umbra acquire --calibration cal.json` with the simulated devices: the capture keeps the raw counts of the
// same scan without calibration, stores the cal.json sensor model, moves its time axis by the mean time
// zero (the per-point rest in time_offset_ps) and takes the wall points of cal.json's geometry; a cal.json
// whose per-point parts do not match the scan is one clear error.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/capture_io.h"
#include "core/json_io.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

std::vector<std::string> Acquire(const testing::TempDir& dir, const std::string& out) {
  return {"acquire",   "--quiet",
          "--scanner", "sim,limit_deg=30",
          "--tagger",  "sim:scene=builtin:T,seed=5,speed=max",
          "--plan",    dir.file("plan.json"),
          "--out",     dir.file(out)};
}

TEST(AcquireCalibrationCli, StoresTheModelAlignsTimeAndTakesTheGeometry) {
  testing::TempDir dir;
  testing::WriteTextFile(dir.file("plan.json"),
                         R"({"mode": "confocal", "grid": [4, 4], "wall_size_m": 0.8, "order": "serpentine",
                             "dwell_s": 0.01, "bins": 128, "bin_width_ps": 16})");
  auto r = testing::RunUmbra(Acquire(dir, "raw.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto raw = ReadCapture(dir.file("raw.h5"));
  ASSERT_TRUE(raw.ok()) << raw.status().message();
  const int n = raw->num_measurements();

  nlohmann::json laser = nlohmann::json::array();
  for (const auto& p : raw->geometry.laser_points) laser.push_back({p.x() + 0.002, p.y() - 0.001, p.z()});
  std::vector<double> zeros(n), offsets(n);
  for (int m = 0; m < n; ++m) zeros[m] = 150.0 + m, offsets[m] = zeros[m] - 10.0;
  nlohmann::json cal = {{"sensor_model", {{"dead_time_ns", 33.0}, {"time_offset_ps", offsets}}},
                        {"time_zero_ps", zeros},
                        {"geometry", {{"laser_points", laser}}}};
  testing::WriteTextFile(dir.file("cal.json"), cal.dump());
  std::vector<std::string> args = Acquire(dir, "calibrated.h5");
  args.insert(args.end(), {"--calibration", dir.file("cal.json")});
  r = testing::RunUmbra(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto c = ReadCapture(dir.file("calibrated.h5"));
  ASSERT_TRUE(c.ok()) << c.status().message();

  ASSERT_EQ(c->num_measurements(), n);
  EXPECT_EQ(c->raw_counts, raw->raw_counts) << "the raw counts are kept";
  ASSERT_TRUE(c->sensor_model.has_value());
  EXPECT_DOUBLE_EQ(c->sensor_model->dead_time_ns, 33.0);
  const double mean_zero = 150.0 + 0.5 * (n - 1);
  EXPECT_NEAR(c->time.start_s, raw->time.start_s - mean_zero * 1e-12, 1e-15);
  ASSERT_EQ(c->sensor_model->time_offset_ps.size(), static_cast<size_t>(n));
  for (int m = 0; m < n; ++m) EXPECT_NEAR(c->sensor_model->time_offset_ps[m], offsets[m] - mean_zero, 1e-9);
  for (int m = 0; m < n; ++m)
    EXPECT_NEAR((c->geometry.laser_points[m] - raw->geometry.laser_points[m]).norm(), std::sqrt(5e-6), 1e-9);

  // Per-point parts of another scan's size: one error naming the file and the key.
  cal["time_zero_ps"] = std::vector<double>(n + 1, 0.0);
  testing::WriteTextFile(dir.file("wrong.json"), cal.dump());
  args = Acquire(dir, "wrong.h5");
  args.insert(args.end(), {"--calibration", dir.file("wrong.json")});
  r = testing::RunUmbra(args);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("time_zero_ps has"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("wrong.json"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace umbra
