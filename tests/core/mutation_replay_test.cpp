// Issue 18: every core reader (native/tal HDF5 captures, v5 .mat plain and compressed, PLY and OBJ meshes,
// sensor model JSON, volumes) over a fixed, seeded corpus of mutations of good files: byte flips,
// truncations, 32-bit fields set to huge, zero or negative values, doubles set to NaN/Inf/1e300, spliced
// copies. Each read must return, either a value or one line naming the file; a crash, hang or bare exception
// fails the whole binary. Deterministic in every build. HDF5 files are mutated in their datasets' stored
// bytes (every value, size field, string descriptor Umbra reads) and by truncation, not in HDF5's own object
// headers: libhdf5 1.10 itself crashes on damaged headers, which no check before it can see (whole-file
// mutations are read in a forked child by hdf5_fuzz_replay_test.cpp).
#include <gtest/gtest.h>
#include <hdf5.h>
#include <matio.h>

#include <cstring>
#include <functional>
#include <random>

#include "core/capture_io.h"
#include "core/mat_file.h"
#include "core/mesh_io.h"
#include "core/sensor_model.h"
#include "core/volume_io.h"
#include "tests/core/byte_mutations.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

using testing::TempDir;

using Ranges = testing::ByteRanges;

// Runs `read` over `mutations` mutations of `seed` written to `path`; returns how many were refused.
int Replay(const std::string& seed, const std::string& path, int mutations, std::uint64_t rng_seed,
           const std::function<Status(const std::string&)>& read, const Ranges& ranges = {}) {
  std::mt19937_64 rng(rng_seed);
  int refused = 0;
  const std::string name = path.substr(path.rfind('/') + 1);
  for (int i = 0; i < mutations; ++i) {
    testing::WriteTextFile(path, testing::MutateBytes(seed, rng, ranges));
    const Status s = read(path);
    if (s.ok()) continue;
    ++refused;
    EXPECT_NE(s.message().find(name), std::string::npos) << "mutation " << i << ": " << s.message();
    EXPECT_EQ(s.message().find('\n'), std::string::npos) << "mutation " << i << ": " << s.message();
  }
  return refused;
}

// Where each dataset of an HDF5 file stores its bytes (contiguous datasets).
Ranges DatasetBytes(const std::string& path) {
  Ranges ranges;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  H5Ovisit(
      f, H5_INDEX_NAME, H5_ITER_INC,
      [](hid_t obj, const char* name, const H5O_info_t* info, void* data) -> herr_t {
        if (info->type != H5O_TYPE_DATASET) return 0;
        const hid_t d = H5Dopen2(obj, name, H5P_DEFAULT);
        const haddr_t at = H5Dget_offset(d);
        if (at != HADDR_UNDEF)
          static_cast<Ranges*>(data)->emplace_back(static_cast<size_t>(at), H5Dget_storage_size(d));
        H5Dclose(d);
        return 0;
      },
      &ranges);
  H5Fclose(f);
  return ranges;
}

Capture SmallCapture() {
  Capture c = Capture::Zeros(ScanGeometry::ConfocalGrid({4, 4}, 1.0), TimeAxis{32, 16e-12, 0.0, false});
  c.raw_counts.assign(c.histograms.size(), 0);
  for (size_t i = 0; i < c.raw_counts.size(); ++i) c.raw_counts[i] = static_cast<std::uint32_t>(i % 7);
  c.HistogramsFromRawCounts();
  c.sensor_model = SensorModel{};
  c.acquisition_order.resize(16);
  for (int i = 0; i < 16; ++i) c.acquisition_order[i] = i;
  return c;
}

TEST(MutationReplay, NativeCapture) {
  TempDir dir;
  ASSERT_TRUE(WriteCapture(SmallCapture(), dir.file("seed.h5")).ok());
  const std::string seed = testing::ReadTextFile(dir.file("seed.h5"));
  const Ranges ranges = DatasetBytes(dir.file("seed.h5"));
  ASSERT_GT(ranges.size(), 10u);
  const int refused = Replay(
      seed, dir.file("m.h5"), 400, 1, [](const std::string& p) { return ReadCapture(p).status(); }, ranges);
  EXPECT_GT(refused, 0);
  // Truncations anywhere.
  for (size_t cut = 0; cut < seed.size(); cut += 97) {
    testing::WriteTextFile(dir.file("cut.h5"), seed.substr(0, cut));
    const Status s = ReadCapture(dir.file("cut.h5")).status();
    EXPECT_FALSE(s.ok()) << cut;
    EXPECT_NE(s.message().find("cut.h5"), std::string::npos) << s.message();
  }
}

TEST(MutationReplay, TalOnlyCapture) {
  TempDir dir;
  ASSERT_TRUE(WriteCapture(SmallCapture(), dir.file("seed.h5"), WriteCaptureOptions{true}).ok());
  const std::string seed = testing::ReadTextFile(dir.file("seed.h5"));
  Replay(
      seed, dir.file("m.h5"), 300, 2, [](const std::string& p) { return ReadCapture(p).status(); },
      DatasetBytes(dir.file("seed.h5")));
}

TEST(MutationReplay, Volume) {
  TempDir dir;
  ASSERT_TRUE(
      WriteVolume(Volume::Zeros({-0.5, 0.5, -0.5, 0.5, 0.1, 1.1}, 4, 4, 8), dir.file("seed.h5")).ok());
  const std::string seed = testing::ReadTextFile(dir.file("seed.h5"));
  Replay(
      seed, dir.file("m.h5"), 300, 3, [](const std::string& p) { return ReadVolume(p).status(); },
      DatasetBytes(dir.file("seed.h5")));
}

void WriteMat(const std::string& path, bool compressed) {
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  ASSERT_NE(mat, nullptr);
  size_t dims[3] = {4, 4, 32};
  std::vector<double> values(4 * 4 * 32);
  for (size_t i = 0; i < values.size(); ++i) values[i] = static_cast<double>(i % 5);
  matvar_t* v = Mat_VarCreate("rect_data", MAT_C_DOUBLE, MAT_T_DOUBLE, 3, dims, values.data(), 0);
  ASSERT_EQ(Mat_VarWrite(mat, v, compressed ? MAT_COMPRESSION_ZLIB : MAT_COMPRESSION_NONE), 0);
  Mat_VarFree(v);
  size_t one[2] = {1, 1};
  double width = 0.5;
  v = Mat_VarCreate("width", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, one, &width, 0);
  ASSERT_EQ(Mat_VarWrite(mat, v, compressed ? MAT_COMPRESSION_ZLIB : MAT_COMPRESSION_NONE), 0);
  Mat_VarFree(v);
  Mat_Close(mat);
}

TEST(MutationReplay, MatPlainAndCompressed) {
  TempDir dir;
  for (bool compressed : {false, true}) {
    SCOPED_TRACE(compressed);
    WriteMat(dir.file("seed.mat"), compressed);
    const std::string seed = testing::ReadTextFile(dir.file("seed.mat"));
    const int refused = Replay(seed, dir.file("m.mat"), 300, compressed ? 5 : 4, [](const std::string& p) {
      auto a = ReadMatArray(p, "rect_data");
      if (a.ok() && a->values.size() != 4u * 4 * 32) return ReadCapture(p).status();
      return a.status();
    });
    EXPECT_GT(refused, 0);
  }
}

TEST(MutationReplay, Meshes) {
  TempDir dir;
  Mesh m;
  m.vertices = {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  m.faces = {{0, 1, 2}, {1, 3, 2}};
  ASSERT_TRUE(WritePly(m, dir.file("seed.ply")).ok());
  Replay(testing::ReadTextFile(dir.file("seed.ply")), dir.file("m.ply"), 300, 6,
         [](const std::string& p) { return ReadMesh(p).status(); });
  const std::string obj = "v 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\nf 1 2 3\nf 2 4 3\n";
  Replay(obj, dir.file("m.obj"), 300, 7, [](const std::string& p) { return ReadMesh(p).status(); });
}

TEST(MutationReplay, SensorModelJson) {
  TempDir dir;
  const std::string seed =
      R"({"irf": {"sigma_ps": 30, "tau_ps": 40, "offset_ps": 5}, "dark_count_rate_hz": 100,
    "background_counts_per_bin": 0.01, "dead_time_ns": 80, "laser_repetition_rate_hz": 1e7, "exposure_s": 0.1,
    "afterpulsing_probability": 0.01, "afterpulsing_tau_ns": 50, "gain": [1, 1, 1, 1]})";
  const int refused = Replay(seed, dir.file("m.json"), 400, 8,
                             [](const std::string& p) { return ReadSensorModelFile(p).status(); });
  EXPECT_GT(refused, 0);
}

}  // namespace
}  // namespace umbra
