#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <utility>

#include "core/sensor_model.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

// The total weight of the IRF discretised at `bin_ps` and its mean time (at the bin centres), in ps.
std::pair<double, double> SumAndMean(const Irf& irf, double bin_ps) {
  double start = 0;
  const std::vector<double> k = irf.Discretise(bin_ps, &start);
  double sum = 0, mean = 0;
  for (size_t i = 0; i < k.size(); ++i) {
    sum += k[i];
    mean += k[i] * (start + (i + 0.5) * bin_ps);
  }
  return {sum, mean};
}

TEST(Irf, GaussianDiscretisationIsNormalisedAndCentred) {
  Irf irf;
  irf.sigma_ps = 30;
  irf.offset_ps = 100;
  const auto [sum, mean] = SumAndMean(irf, 4.0);
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_NEAR(mean, 100.0, 0.5);
  EXPECT_NEAR(irf.fwhm_ps(), 70.64, 0.01);
}

TEST(Irf, EmgHasALateTail) {
  Irf irf;
  irf.model = IrfModel::kEmg;
  irf.sigma_ps = 10;
  irf.tau_ps = 50;
  const auto [sum, mean] = SumAndMean(irf, 2.0);
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_NEAR(mean, 50.0, 1.0);  // the EMG mean is offset + tau
  EXPECT_GT(irf.fwhm_ps(), 2.35 * 10);
}

TEST(Irf, TwoTailModelWithAZeroFastTailIsAGaussianPlusOneTail) {
  // tau_ps = 0 is valid (no fast tail, as for kEmg); the EMG formula itself overflows as tau -> 0.
  Irf irf;
  irf.model = IrfModel::kEmg2;
  irf.sigma_ps = 25.5;
  irf.tau_ps = 0;
  irf.tau2_ps = 166;
  irf.tail2_fraction = 0.28;
  double start = 0;
  for (double v : irf.Discretise(4.0, &start)) ASSERT_TRUE(std::isfinite(v) && v >= 0.0);
  const auto [sum, mean] = SumAndMean(irf, 4.0);
  EXPECT_NEAR(sum, 1.0, 1e-9);
  EXPECT_NEAR(mean, 0.28 * 166, 1.0);  // the mixture's mean: the slow share times its tail
}

TEST(Irf, ZeroWidthIsADelta) {
  Irf irf;
  irf.sigma_ps = 0;
  double start = 0;
  const std::vector<double> k = irf.Discretise(4.0, &start);
  int nonzero = 0;
  for (double v : k) nonzero += v > 0;
  EXPECT_EQ(nonzero, 1);
}

TEST(SensorModel, JsonRoundTripKeepsEveryParameter) {
  SensorModel m;
  m.irf.model = IrfModel::kEmg;
  m.irf.sigma_ps = 12;
  m.irf.tau_ps = 40;
  m.dead_time_ns = 77;
  m.afterpulsing_probability = 0.02;
  m.gain = {1.0, 0.9};
  const nlohmann::json j = SensorModelToJson(m);
  EXPECT_EQ(j["irf"]["model"], "emg");
  EXPECT_TRUE(j["irf"].contains("fwhm_ps"));
  auto back = SensorModelFromJson(j, "test.json");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->irf.model, IrfModel::kEmg);
  EXPECT_DOUBLE_EQ(back->dead_time_ns, 77);
  EXPECT_EQ(back->gain.size(), 2u);
  for (const SensorParameter& p : SensorParameters())
    EXPECT_DOUBLE_EQ(*GetSensorParameter(m, p.name), *GetSensorParameter(*back, p.name)) << p.name;
}

TEST(SensorModel, BadJsonNamesFileAndField) {
  auto r = SensorModelFromJson(nlohmann::json{{"dead_time_ns", "fast"}}, "cal.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("cal.json"), std::string::npos);
  EXPECT_NE(r.status().message().find("dead_time_ns"), std::string::npos);
  EXPECT_FALSE(SensorModelFromJson(nlohmann::json{{"irf", {{"model", "lorentz"}}}}, "x").ok());
  EXPECT_FALSE(SensorModelFromJson(nlohmann::json{{"afterpulsing_probability", 1.5}}, "x").ok());
}

TEST(SensorModel, ReadsCalFileWrapper) {
  testing::TempDir dir;
  testing::WriteTextFile(dir.file("cal.json"),
                         R"({"sensor_model": {"irf": {"fwhm_ps": 60}}, "uncertainty": {}})");
  auto r = ReadSensorModelFile(dir.file("cal.json"));
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_NEAR(r->irf.fwhm_ps(), 60.0, 1e-9);
  testing::WriteTextFile(dir.file("bad.json"), "{ not json");
  EXPECT_FALSE(ReadSensorModelFile(dir.file("bad.json")).ok());
}

TEST(SensorModel, ParametersCanBeSetByName) {
  SensorModel m;
  ASSERT_TRUE(SetSensorParameter(m, "irf.sigma_ps", 7.0).ok());
  EXPECT_DOUBLE_EQ(m.irf.sigma_ps, 7.0);
  EXPECT_FALSE(SetSensorParameter(m, "nope", 1).ok());
}

}  // namespace
}  // namespace umbra
