// Issue 18: the .mat and HDF5 readers check what a file declares against what it holds before allocating:
// an array larger than its data, a compressed stream cut short, a decompression bomb, a dataset declaring
// gigabytes over a small file. Each gives one error naming the file and the variable or dataset.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <matio.h>
#include <zlib.h>

#include <cstring>
#include <filesystem>

#include "core/internal/hdf5_file.h"
#include "core/mat_file.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

void ExpectError(const Status& s, const std::string& file, const std::string& what) {
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(file), std::string::npos) << s.message();
  EXPECT_NE(s.message().find(what), std::string::npos) << s.message();
  EXPECT_EQ(s.message().find('\n'), std::string::npos) << s.message();
}

// A v5 .mat holding a 16 x 16 x 256 double array `rect_data` of ones.
void WriteMat(const std::string& path, bool compressed) {
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  ASSERT_NE(mat, nullptr);
  size_t dims[3] = {16, 16, 256};
  std::vector<double> values(16 * 16 * 256);
  for (size_t i = 0; i < values.size(); ++i) values[i] = 1.0 + static_cast<double>(i % 97);
  matvar_t* v = Mat_VarCreate("rect_data", MAT_C_DOUBLE, MAT_T_DOUBLE, 3, dims, values.data(), 0);
  ASSERT_NE(v, nullptr);
  ASSERT_EQ(Mat_VarWrite(mat, v, compressed ? MAT_COMPRESSION_ZLIB : MAT_COMPRESSION_NONE), 0);
  Mat_VarFree(v);
  Mat_Close(mat);
}

std::uint32_t U32(const std::string& s, size_t at) {
  std::uint32_t v;
  std::memcpy(&v, s.data() + at, 4);
  return v;
}
void PutU32(std::string& s, size_t at, std::uint32_t v) { std::memcpy(s.data() + at, &v, 4); }

TEST(HostileMat, BothLayoutsOfAGoodFileRead) {
  TempDir dir;
  for (bool compressed : {false, true}) {
    const std::string path = dir.file(compressed ? "z.mat" : "u.mat");
    WriteMat(path, compressed);
    auto a = ReadMatArray(path, "rect_data");
    ASSERT_TRUE(a.ok()) << a.status().message();
    EXPECT_EQ(a->numel(), 16u * 16 * 256);
    EXPECT_EQ(a->values[500], 1.0 + 500 % 97);
  }
}

TEST(HostileMat, ArrayDeclaringMoreThanItsDataIsRefused) {
  TempDir dir;
  WriteMat(dir.file("u.mat"), false);
  std::string bytes = testing::ReadTextFile(dir.file("u.mat"));
  // Header (128), miMATRIX tag (8), array flags (16), dimensions tag (8) then the three int32 dimensions.
  ASSERT_EQ(U32(bytes, 128), 14u);
  ASSERT_EQ(U32(bytes, 160), 16u);
  PutU32(bytes, 160, 64);
  PutU32(bytes, 164, 64);
  PutU32(bytes, 168, 2048);
  testing::WriteTextFile(dir.file("big.mat"), bytes);
  ExpectError(ReadMatArray(dir.file("big.mat"), "rect_data").status(), "big.mat",
              "declares 8388608 elements");
  // Dimensions of 2^31 - 1 each: refused by count, nothing allocated.
  PutU32(bytes, 160, 0x7FFFFFFF);
  PutU32(bytes, 164, 0x7FFFFFFF);
  testing::WriteTextFile(dir.file("huge.mat"), bytes);
  ExpectError(ReadMatArray(dir.file("huge.mat"), "rect_data").status(), "huge.mat", "more than");
}

TEST(HostileMat, CompressedStreamCutShortIsRefused) {
  TempDir dir;
  WriteMat(dir.file("z.mat"), true);
  std::string bytes = testing::ReadTextFile(dir.file("z.mat"));
  ASSERT_EQ(U32(bytes, 128), 15u);  // miCOMPRESSED
  // Cut the stream in half and make the element's size agree, so only the stream itself tells.
  const std::uint32_t half = U32(bytes, 132) / 2;
  bytes.resize(136 + half);
  PutU32(bytes, 132, half);
  testing::WriteTextFile(dir.file("cut.mat"), bytes);
  ExpectError(ReadMatArray(dir.file("cut.mat"), "rect_data").status(), "cut.mat", "cut short");
}

TEST(HostileMat, DecompressionBombIsRefusedBeforeInflating) {
  TempDir dir;
  WriteMat(dir.file("z.mat"), true);
  const std::string good = testing::ReadTextFile(dir.file("z.mat"));
  // An inner miMATRIX declaring 8 GB, followed by a few KB of zeros, compressed.
  std::string inner(4096, '\0');
  PutU32(inner, 0, 14);
  PutU32(inner, 4, 0xFFFFFFF0u);
  uLongf size = compressBound(inner.size());
  std::string z(size, '\0');
  ASSERT_EQ(compress2(reinterpret_cast<Bytef*>(z.data()), &size, reinterpret_cast<const Bytef*>(inner.data()),
                      inner.size(), 9),
            Z_OK);
  z.resize(size);
  std::string bytes = good.substr(0, 128) + std::string(8, '\0') + z;
  PutU32(bytes, 128, 15);
  PutU32(bytes, 132, static_cast<std::uint32_t>(z.size()));
  testing::WriteTextFile(dir.file("bomb.mat"), bytes);
  ExpectError(ReadMatArray(dir.file("bomb.mat"), "rect_data").status(), "bomb.mat", "decompression bomb");
}

TEST(HostileHdf5, DatasetDeclaringMoreThanTheFileStoresIsRefused) {
  TempDir dir;
  const std::string path = dir.file("a.h5");
  {
    auto f = h5::File::Create(path);
    ASSERT_TRUE(f.ok());
    ASSERT_TRUE(f->Write("small", {4}, std::vector<float>{1, 2, 3, 4}).ok());
    // Declared, never written: no storage.
    const hsize_t shape[2] = {1u << 16, 1u << 14};
    const hid_t space = H5Screate_simple(2, shape, nullptr);
    const hid_t d =
        H5Dcreate2(f->id(), "declared", H5T_NATIVE_FLOAT, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(d, 0);
    H5Dclose(d);
    // Chunked and compressed, one chunk written of 2^30 declared elements.
    const hsize_t big[1] = {1u << 30}, chunk[1] = {1u << 12};
    const hid_t bspace = H5Screate_simple(1, big, nullptr);
    const hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(plist, 1, chunk);
    H5Pset_deflate(plist, 9);
    const hid_t z = H5Dcreate2(f->id(), "bomb", H5T_NATIVE_FLOAT, bspace, H5P_DEFAULT, plist, H5P_DEFAULT);
    ASSERT_GE(z, 0);
    std::vector<float> ones(chunk[0], 1.0f);
    const hid_t mem = H5Screate_simple(1, chunk, nullptr);
    const hsize_t start[1] = {0};
    H5Sselect_hyperslab(bspace, H5S_SELECT_SET, start, nullptr, chunk, nullptr);
    ASSERT_GE(H5Dwrite(z, H5T_NATIVE_FLOAT, mem, bspace, H5P_DEFAULT, ones.data()), 0);
    H5Sclose(mem);
    H5Dclose(z);
    H5Pclose(plist);
    H5Sclose(bspace);
    H5Sclose(space);
    ASSERT_TRUE(f->Close().ok());
  }
  EXPECT_LT(fs::file_size(path), 1u << 20);
  auto f = h5::File::OpenReadOnly(path);
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->Read<float>("small")->size(), 4u);
  ExpectError(f->Read<float>("declared").status(), "a.h5",
              "'declared': declares 4294967296 bytes but the file stores 0");
  ExpectError(f->Read<float>("bomb").status(), "a.h5", "decompression bomb");
}

TEST(HostileHdf5, CompressedDatasetWithinTheRatioReads) {
  TempDir dir;
  const std::string path = dir.file("z.h5");
  {
    auto f = h5::File::Create(path);
    ASSERT_TRUE(f.ok());
    const hsize_t n[1] = {1u << 16};
    const hid_t space = H5Screate_simple(1, n, nullptr);
    const hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(plist, 1, n);
    H5Pset_deflate(plist, 6);
    const hid_t d = H5Dcreate2(f->id(), "x", H5T_NATIVE_FLOAT, space, H5P_DEFAULT, plist, H5P_DEFAULT);
    std::vector<float> v(n[0]);
    for (size_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>(i % 97);
    ASSERT_GE(H5Dwrite(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);
    H5Dclose(d);
    H5Pclose(plist);
    H5Sclose(space);
    ASSERT_TRUE(f->Close().ok());
  }
  auto f = h5::File::OpenReadOnly(path);
  ASSERT_TRUE(f.ok());
  auto x = f->Read<float>("x");
  ASSERT_TRUE(x.ok()) << x.status().message();
  EXPECT_EQ((*x)[1000], 1000 % 97);
}

TEST(HostileHdf5, CloseReportsAFullDevice) {
  // /dev/full takes the open and fails every write: the error must come back from Close().
  auto f = h5::File::Create("/dev/full");
  ASSERT_TRUE(f.ok());
  ASSERT_TRUE(f->Write("x", {1024}, std::vector<double>(1024, 1.0)).ok());
  const Status s = f->Close();
  ExpectError(s, "/dev/full", "No space left");
}

}  // namespace
}  // namespace umbra
