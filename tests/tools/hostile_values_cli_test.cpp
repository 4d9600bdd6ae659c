// Issue 18 through the `umbra` executable: damaged captures (huge declared grids, absurd time axes, NaN and
// Inf values, inconsistent fields) and absurd options give one clear error, exit 1 (2 for bad usage), never a
// crash, a hang or an unbounded allocation. Each run is killed after a bound, so a hang fails the test.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "core/capture_io.h"
#include "tests/support/native_file_edit.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

constexpr int kBoundS = 60;

testing::CommandResult RunBounded(const std::vector<std::string>& args) {
  return testing::RunUmbraWithin(kBoundS, args);
}

// Exit code `code` (1: bad input, 2: bad usage), one line on stderr naming `what` (bad usage: and CLI11's
// "Run with --help" line), no number of hundreds of digits.
void ExpectRefused(const testing::CommandResult& r, const std::string& what, int code = 1) {
  EXPECT_EQ(r.exit_code, code) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), code == 2 ? 2 : 1) << r.err;
  EXPECT_EQ(r.err.find("0000000000000000"), std::string::npos) << r.err;
}

void Simulate(const std::string& out) {
  const auto r = RunBounded({"simulate", "-q", "--scene", "builtin:T", "--grid", "16x16", "--bins", "128",
                             "--bin-width-ps", "32", "--photons", "1e3", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

// Overwrites the values of an existing dataset of a native capture (same size), through the HDF5 C API.
template <typename T>
void Overwrite(const std::string& path, const std::string& name, const std::vector<T>& values, hid_t type) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  ASSERT_GE(d, 0) << name;
  const hid_t space = H5Dget_space(d);
  ASSERT_EQ(H5Sget_simple_extent_npoints(space), static_cast<hssize_t>(values.size())) << name;
  EXPECT_GE(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  H5Sclose(space);
  H5Dclose(d);
  H5Fclose(f);
}

// Replaces dataset `name` by a new one of `shape` holding `values`.
template <typename T>
void Replace(const std::string& path, const std::string& name, const std::vector<hsize_t>& shape,
             const std::vector<T>& values, hid_t type) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  H5Ldelete(f, name.c_str(), H5P_DEFAULT);
  const hid_t space = H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr);
  const hid_t d = H5Dcreate2(f, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(d, 0) << name;
  EXPECT_GE(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  H5Dclose(d);
  H5Sclose(space);
  H5Fclose(f);
}

// A copy of the good capture with one change.
class DamagedCapture : public ::testing::Test {
 protected:
  void SetUp() override {
    Simulate(dir_.file("good.h5"));
    ASSERT_FALSE(HasFailure());
  }
  std::string Copy(const std::string& name) {
    fs::copy_file(dir_.file("good.h5"), dir_.file(name));
    return dir_.file(name);
  }
  // info, convert and every method refuse `path` with a message naming it and `what`.
  void ExpectEveryCommandRefuses(const std::string& path, const std::string& what) {
    ExpectRefused(RunBounded({"info", path}), what);
    ExpectRefused(RunBounded({"convert", path, dir_.file("out.h5")}), what);
    for (const char* method : {"bp", "fbp", "lct", "fk", "phasor"}) {
      SCOPED_TRACE(method);
      const auto r = RunBounded(
          {"reconstruct", "-q", "--method", method, "--voxels", "16", "--in", path, "--out", dir_.file("r")});
      ExpectRefused(r, what);
      EXPECT_NE(r.err.find(fs::path(path).filename().string()), std::string::npos) << r.err;
    }
    EXPECT_FALSE(fs::exists(dir_.file("out.h5")));
    EXPECT_FALSE(fs::exists(dir_.file("r")));
  }
  TempDir dir_;
};

TEST_F(DamagedCapture, StoredLaserGridLargerThanTheDataIsRefused) {
  const std::string path = Copy("grid.h5");
  testing::EditUmbraJson(path, [](nlohmann::json& j) { j["geometry"]["laser_grid"] = {100000, 100000}; });
  ExpectEveryCommandRefuses(path, "laser grid 100000x100000");
}

TEST_F(DamagedCapture, AbsurdBinWidthIsRefused) {
  const std::string path = Copy("dt.h5");
  Overwrite<double>(path, "delta_t", {1e300}, H5T_NATIVE_DOUBLE);
  ExpectEveryCommandRefuses(path, "bin width");
}

TEST_F(DamagedCapture, NonFiniteLaserOriginIsRefused) {
  const std::string path = Copy("origin.h5");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Overwrite<double>(path, "laser_xyz", {nan, 0, -1}, H5T_NATIVE_DOUBLE);
  ExpectEveryCommandRefuses(path, "laser origin");
}

TEST_F(DamagedCapture, NanInfAndHugeHistogramValuesAreRefused) {
  for (double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(), 1e300}) {
    SCOPED_TRACE(bad);
    const std::string path = Copy("h.h5");
    auto c = ReadCapture(path);
    ASSERT_TRUE(c.ok());
    // H is time-first on disk: (bins, Sx, Sy); float64 so that 1e300 is stored as such.
    std::vector<double> h(c->histograms.size(), 1.0);
    h[1234] = bad;
    Replace<double>(path, "H", {128, 16, 16}, h, H5T_NATIVE_DOUBLE);  // float H: the histograms alone
    ExpectEveryCommandRefuses(path, "histogram value");
    fs::remove(path);
  }
}

TEST_F(DamagedCapture, NegativeRawCountsAreRefused) {
  const std::string path = Copy("neg.h5");
  std::vector<std::int32_t> raw(128 * 16 * 16, 2);
  raw[77] = -5;
  Replace<std::int32_t>(path, "H", {128, 16, 16}, raw, H5T_NATIVE_INT32);  // integer H: the raw counts
  ExpectRefused(RunBounded({"info", path}), "count -5");
  ExpectRefused(RunBounded({"convert", path, dir_.file("out.h5")}), "'H'");
}

TEST_F(DamagedCapture, ShortOrDuplicatedAcquisitionOrderIsRefused) {
  std::vector<std::int32_t> order(256);
  for (int i = 0; i < 256; ++i) order[i] = i;
  std::vector<std::int32_t> shorter(order.begin(), order.begin() + 100);
  std::string path = Copy("short.h5");
  testing::ReplaceRootAttribute<std::int32_t>(path, "umbra_acquisition_order", {100}, shorter,
                                              H5T_NATIVE_INT32);
  ExpectRefused(RunBounded({"info", path}), "acquisition order");
  std::vector<std::int32_t> twice = order;
  twice[5] = 6;
  path = Copy("dup.h5");
  testing::ReplaceRootAttribute<std::int32_t>(path, "umbra_acquisition_order", {256}, twice,
                                              H5T_NATIVE_INT32);
  ExpectRefused(RunBounded({"info", path}), "measurement 5 0 times");
  ExpectRefused(RunBounded({"reconstruct", "--method", "bp", "--in", path, "--out", dir_.file("r")}),
                "acquisition order");
}

TEST_F(DamagedCapture, GainsOfTheWrongLengthAreRefused) {
  const std::string path = Copy("gain.h5");
  testing::EditUmbraJson(path, [](nlohmann::json& j) { j["sensor_model"] = {{"gain", {1.0, 1.0, 1.0}}}; });
  ExpectRefused(RunBounded({"info", path}), "3 gains for 256 measurements");
}

TEST_F(DamagedCapture, DatasetDeclaringFourGigaElementsIsRefusedBeforeAllocating) {
  const std::string path = Copy("big.h5");
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  H5Ldelete(f, "H", H5P_DEFAULT);
  // Declared, never written: HDF5 stores nothing and would hand back 16 GiB of fill values.
  const std::vector<hsize_t> shape = {hsize_t{1} << 24, 16, 16};
  const hid_t space = H5Screate_simple(3, shape.data(), nullptr);
  const hid_t d = H5Dcreate2(f, "H", H5T_NATIVE_FLOAT, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(d, 0);
  H5Dclose(d);
  H5Sclose(space);
  H5Fclose(f);
  EXPECT_LT(fs::file_size(path), 1u << 20);
  const auto r = RunBounded({"info", path});
  ExpectRefused(r, "'H'");
  EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
}

TEST(HostileValuesCli, ReconstructOptionsOutOfRangeAreRefused) {
  TempDir dir;
  Simulate(dir.file("c.h5"));
  auto recon = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"reconstruct", "-q", "--in", dir.file("c.h5"), "--out", dir.file("r")};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunBounded(args);
  };
  ExpectRefused(recon({"--method", "fk", "--threads", "100000"}), "threads 100000");
  ExpectRefused(recon({"--method", "phasor", "--threads", "100000"}), "threads 100000");
  ExpectRefused(recon({"--method", "bp", "--threads", "100000"}), "threads 100000");
  ExpectRefused(recon({"--method", "fbp", "--log-sigma", "1e9"}), "log sigma");
  ExpectRefused(recon({"--method", "bp", "--voxels", "0"}), "--voxels", 2);
  ExpectRefused(recon({"--method", "bp", "--gate", "nan"}), "gate");
  ExpectRefused(recon({"--method", "bp", "--volume", "-1,1,-1,1,0,inf"}), "volume");
  ExpectRefused(recon({"--method", "bp", "--volume", "-1,1,-1,1,-2,-1"}), "behind the wall");
  ExpectRefused(recon({"--method", "phasor", "--wavelength", "0"}), "--wavelength", 2);
  ExpectRefused(recon({"--method", "phasor", "--wavelength", "nan"}), "--wavelength", 2);
  EXPECT_FALSE(fs::exists(dir.file("r")));
}

TEST(HostileValuesCli, SimulateOptionsThatWouldRunUnboundedAreRefused) {
  TempDir dir;
  auto sim = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"simulate", "-q", "--scene", "builtin:T", "--out", dir.file("s.h5")};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunBounded(args);
  };
  ExpectRefused(sim({"--bin-width-ps", "1e300"}), "--bin-width-ps");
  ExpectRefused(sim({"--bins", "2000000000"}), "--bins");
  ExpectRefused(sim({"--bounces", "4", "--samples", "2147483647"}), "--max-subpaths");
  ExpectRefused(sim({"--photons", "inf"}), "--photons");
  ExpectRefused(sim({"--roughness", "-1"}), "--roughness");
  ExpectRefused(sim({"--seed", "-1"}), "--seed", 2);
  ExpectRefused(sim({"--grid", "100000x100000"}), "--grid", 2);
  ExpectRefused(sim({"--grid", "1024x1024", "--laser-grid", "1024x1024"}), "histogram values");
  for (const char* model : {R"({"dark_count_rate_hz": 1e300})", R"({"background_counts_per_bin": 1e300})",
                            R"({"dead_time_ns": 1e12})", R"({"laser_repetition_rate_hz": 1e-3})"}) {
    SCOPED_TRACE(model);
    testing::WriteTextFile(dir.file("sensor.json"), model);
    ExpectRefused(sim({"--sensor", dir.file("sensor.json")}), "sensor.json");
  }
  EXPECT_EQ(testing::ListDir(dir.path()), std::vector<std::string>{"sensor.json"});
}

TEST(HostileValuesCli, AcquireRefusesScansThatWouldRunUnbounded) {
  TempDir dir;
  auto plan = [&](const std::string& fields) {
    testing::WriteTextFile(
        dir.file("plan.json"),
        R"({"mode": "confocal", "grid": [2, 2], "wall_size_m": 0.5, "bins": 16, "bin_width_ps": 16, )" +
            fields + "}");
    return dir.file("plan.json");
  };
  auto acquire = [&](const std::string& tagger, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"acquire", "-q",     "--scanner",           "sim",   "--tagger",
                                     tagger,    "--plan", dir.file("plan.json"), "--out", dir.file("a.h5")};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunBounded(args);
  };
  const std::string tagger = "sim:scene=builtin:T,speed=max";
  plan(R"("dwell_s": 1e6)");
  ExpectRefused(acquire(tagger), "dwell_s");
  plan(R"("dwell_s": 0.001, "repeats": 5000000)");
  ExpectRefused(acquire(tagger), "repeats");
  plan(R"("dwell_s": 100, "repeats": 10000)");
  ExpectRefused(acquire(tagger), "split the scan");
  plan(R"("dwell_s": 0.001)");
  ExpectRefused(acquire("sim:scene=builtin:T,speed=1e-9"), "speed");
  ExpectRefused(acquire(tagger, {"--sync-divider", "1073741824"}), "sync_divider");
  EXPECT_EQ(testing::ListDir(dir.path()), std::vector<std::string>{"plan.json"});
}

}  // namespace
}  // namespace umbra
