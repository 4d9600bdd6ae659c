// The native file (tal's datasets, Umbra's data in root attributes): bit-exact round trips per layout, the
// tal layout on disk as h5py sees it, only tal's top-level keys, H once and compressed, format 1 files (the
// /umbra group) still read, files as tal writes them, and tal-only writing.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/capture_io.h"
#include "core/internal/hdf5_file.h"
#include "core/units.h"
#include "tests/core/capture_test_files.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

using testing::ExpectSameCapture;
using testing::ExpectSameGeometry;
using testing::FullCapture;
using testing::TempDir;

class NativeRoundTrip : public ::testing::TestWithParam<ScanLayout> {};

TEST_P(NativeRoundTrip, IsBitExact) {
  TempDir dir;
  const Capture c = FullCapture(GetParam());
  ASSERT_TRUE(c.Validate().ok()) << c.Validate().ToString();
  const std::string path = dir.file("c.h5");
  ASSERT_TRUE(WriteCapture(c, path).ok());
  auto back = ReadCapture(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameCapture(c, *back);
  auto format = DetectCaptureFormat(path);
  ASSERT_TRUE(format.ok());
  EXPECT_EQ(*format, "native");
}

TEST_P(NativeRoundTrip, MinimalCaptureWithoutOptionalParts) {
  TempDir dir;
  Capture c = FullCapture(GetParam());
  c.raw_counts.clear();
  c.sensor_model.reset();
  c.acquisition_order.clear();
  c.auxiliary.clear();
  c.scene_info.clear();
  c.provenance = nlohmann::json::object();
  ASSERT_TRUE(WriteCapture(c, dir.file("c.h5")).ok());
  auto back = ReadCapture(dir.file("c.h5"));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameCapture(c, *back);
}

INSTANTIATE_TEST_SUITE_P(Layouts, NativeRoundTrip,
                         ::testing::Values(ScanLayout::kConfocalGrid, ScanLayout::kSingleLaserGrid,
                                           ScanLayout::kLaserSensorGrids, ScanLayout::kSensorList,
                                           ScanLayout::kPairList));

// What tal (h5py) sees: dataset names, shapes, enum types with tal's member names, metres.
std::string EnumMemberName(hid_t file, const char* dataset) {
  hid_t d = H5Dopen2(file, dataset, H5P_DEFAULT);
  hid_t t = H5Dget_type(d);
  EXPECT_EQ(H5Tget_class(t), H5T_ENUM);
  hid_t base = H5Tget_super(t);
  EXPECT_EQ(H5Tget_class(base), H5T_INTEGER);
  std::int32_t value = -1;
  H5Dread(d, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, &value);
  char name[64] = {};
  H5Tenum_nameof(t, &value, name, sizeof(name));
  H5Tclose(base);
  H5Tclose(t);
  H5Dclose(d);
  return name;
}

std::vector<hsize_t> DatasetShape(const std::string& path, const char* dataset) {
  auto info = h5::File::OpenReadOnly(path)->Info(dataset);
  EXPECT_TRUE(info.ok()) << dataset;
  return info.ok() ? info->shape : std::vector<hsize_t>{};
}

TEST(TalLayout, DatasetsShapesEnumsAndMetres) {
  TempDir dir;
  Capture c = FullCapture(ScanLayout::kLaserSensorGrids);
  ASSERT_TRUE(WriteCapture(c, dir.file("c.h5")).ok());
  hid_t f = H5Fopen(dir.file("c.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(EnumMemberName(f, "H_format"), "T_Lx_Ly_Sx_Sy");
  EXPECT_EQ(EnumMemberName(f, "sensor_grid_format"), "X_Y_3");
  EXPECT_EQ(EnumMemberName(f, "laser_grid_format"), "X_Y_3");
  EXPECT_EQ(DatasetShape(dir.file("c.h5"), "H"), (std::vector<hsize_t>{7, 2, 2, 3, 2}));
  EXPECT_EQ(DatasetShape(dir.file("c.h5"), "sensor_grid_xyz"), (std::vector<hsize_t>{3, 2, 3}));
  EXPECT_EQ(DatasetShape(dir.file("c.h5"), "laser_grid_normals"), (std::vector<hsize_t>{2, 2, 3}));
  // The raw counts differ from these histograms: an attribute of H's shape.
  hid_t raw = H5Aopen_by_name(f, "/", "umbra_raw_counts", H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(raw, 0);
  hid_t raw_space = H5Aget_space(raw);
  std::vector<hsize_t> raw_dims(5);
  EXPECT_EQ(H5Sget_simple_extent_dims(raw_space, raw_dims.data(), nullptr), 5);
  EXPECT_EQ(raw_dims, (std::vector<hsize_t>{7, 2, 2, 3, 2}));
  H5Sclose(raw_space);
  H5Aclose(raw);
  // H is time-first: H[t][lx][ly][sx][sy] = histogram of measurement (lx*ly_n + ly) * 6 + sx * 2 + sy.
  std::vector<float> h(7 * 24);
  hid_t d = H5Dopen2(f, "H", H5P_DEFAULT);
  H5Dread(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, h.data());
  H5Dclose(d);
  const int m = (1 * 2 + 0) * 6 + 2 * 2 + 1;  // laser (1, 0), sensor (2, 1)
  EXPECT_EQ(h[3 * 24 + m], c.histogram(m)[3]);
  double delta_t = 0;
  d = H5Dopen2(f, "delta_t", H5P_DEFAULT);
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &delta_t);
  H5Dclose(d);
  EXPECT_NEAR(delta_t, 4.1e-12 * kSpeedOfLight, 1e-15);
  H5Fclose(f);
}

TEST(TalLayout, PairListOnAGridKeepsTalsPairedGridShape) {
  TempDir dir;
  ASSERT_TRUE(WriteCapture(FullCapture(ScanLayout::kPairList), dir.file("c.h5")).ok());
  hid_t f = H5Fopen(dir.file("c.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_EQ(EnumMemberName(f, "H_format"), "T_Sx_Sy");
  EXPECT_EQ(DatasetShape(dir.file("c.h5"), "laser_grid_xyz"),
            DatasetShape(dir.file("c.h5"), "sensor_grid_xyz"));
  H5Fclose(f);
}

// A file as tal's write_hdf5 makes it with h5py: float32 arrays, enums of shape (1,) with an int base,
// a numpy bool, a YAML string, t_start None (h5py.Empty), no /umbra group.
void WriteTalStyle(const std::string& path, int h_format, std::vector<hsize_t> h_shape,
                   std::vector<hsize_t> sensor_shape, std::vector<hsize_t> laser_shape,
                   bool laser_equals_sensor) {
  auto f = h5::File::Create(path);
  ASSERT_TRUE(f.ok());
  size_t n = 1;
  for (hsize_t s : h_shape) n *= s;
  std::vector<float> h(n);
  for (size_t i = 0; i < n; ++i) h[i] = static_cast<float>(i % 13);
  ASSERT_TRUE(f->Write("H", h_shape, h).ok());
  ASSERT_TRUE(
      f->WriteEnum("H_format",
                   {{"UNKNOWN", 0}, {"T_Sx_Sy", 1}, {"T_Lx_Ly_Sx_Sy", 2}, {"T_Si", 3}, {"T_Li_Si", 4}},
                   h_format)
          .ok());
  auto grid = [&](const char* name, std::vector<hsize_t> shape, float offset) {
    size_t count = 1;
    for (hsize_t s : shape) count *= s;
    std::vector<float> xyz;
    for (size_t i = 0; i < count; ++i) xyz.insert(xyz.end(), {0.1f * i + offset, -0.05f * i, 0.0f});
    shape.push_back(3);
    ASSERT_TRUE(f->Write(name, shape, xyz).ok());
  };
  grid("sensor_grid_xyz", sensor_shape, 0.0f);
  grid("laser_grid_xyz", laser_shape, laser_equals_sensor ? 0.0f : 0.3f);
  const int grid_format = sensor_shape.size() == 2 ? 2 : 1;
  ASSERT_TRUE(
      f->WriteEnum("sensor_grid_format", {{"UNKNOWN", 0}, {"N_3", 1}, {"X_Y_3", 2}}, grid_format).ok());
  ASSERT_TRUE(f->WriteEnum("laser_grid_format", {{"UNKNOWN", 0}, {"N_3", 1}, {"X_Y_3", 2}},
                           laser_shape.size() == 2 ? 2 : 1)
                  .ok());
  const std::vector<float> origin = {0.0f, 0.0f, 1.0f};
  ASSERT_TRUE(f->Write("sensor_xyz", {3}, origin).ok());
  ASSERT_TRUE(f->Write("laser_xyz", {3}, origin).ok());
  const float delta_t = 0.003f;
  ASSERT_TRUE(f->Write("delta_t", {}, &delta_t).ok());
  hid_t space = H5Screate(H5S_NULL);  // h5py.Empty(float): t_start None
  hid_t d = H5Dcreate2(f->id(), "t_start", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dclose(d);
  H5Sclose(space);
  ASSERT_TRUE(f->WriteBool("t_accounts_first_and_last_bounces", true).ok());
  ASSERT_TRUE(f->WriteString("scene_info", "original_format: HDF5_TAL\n").ok());
}

TEST(TalRead, ConfocalBySameGrids) {
  TempDir dir;
  WriteTalStyle(dir.file("t.h5"), 1, {5, 3, 4}, {3, 4}, {3, 4}, true);
  auto c = ReadCapture(dir.file("t.h5"));
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->geometry.layout, ScanLayout::kConfocalGrid);
  EXPECT_EQ(c->geometry.sensor_grid, (GridSize{3, 4}));
  EXPECT_EQ(c->time.bins, 5);
  EXPECT_NEAR(c->time.bin_width_m(), 0.003, 1e-9);
  EXPECT_EQ(c->time.start_s, 0.0);
  EXPECT_TRUE(c->time.includes_wall_legs);
  EXPECT_FALSE(c->has_raw_counts());
  // H[t][sx][sy] = (t * 12 + sx * 4 + sy) % 13
  EXPECT_EQ(c->histogram(1 * 4 + 2)[3], static_cast<float>((3 * 12 + 6) % 13));
  EXPECT_EQ(*DetectCaptureFormat(dir.file("t.h5")), "tal");
}

TEST(TalRead, LayoutsByTalsRules) {
  TempDir dir;
  WriteTalStyle(dir.file("single.h5"), 1, {4, 2, 2}, {2, 2}, {1, 1}, false);
  WriteTalStyle(dir.file("paired.h5"), 1, {4, 2, 2}, {2, 2}, {2, 2}, false);
  WriteTalStyle(dir.file("list.h5"), 3, {4, 6}, {6}, {1}, false);
  WriteTalStyle(dir.file("lisi.h5"), 4, {4, 3, 6}, {6}, {3}, false);
  auto single = ReadCapture(dir.file("single.h5"));
  auto paired = ReadCapture(dir.file("paired.h5"));
  auto list = ReadCapture(dir.file("list.h5"));
  auto lisi = ReadCapture(dir.file("lisi.h5"));
  ASSERT_TRUE(single.ok() && paired.ok() && list.ok() && lisi.ok());
  EXPECT_EQ(single->geometry.layout, ScanLayout::kSingleLaserGrid);
  EXPECT_EQ(paired->geometry.layout, ScanLayout::kPairList);
  EXPECT_EQ(list->geometry.layout, ScanLayout::kSensorList);
  EXPECT_EQ(lisi->geometry.layout, ScanLayout::kLaserSensorGrids);
  EXPECT_EQ(lisi->num_measurements(), 18);
  // (T, Li, Si): measurement l * 6 + s holds H[:, l, s].
  EXPECT_EQ(lisi->histogram(2 * 6 + 5)[1], static_cast<float>((1 * 18 + 17) % 13));
}

TEST(TalRead, IntegerHIsKeptAsExactCounts) {
  TempDir dir;
  {
    auto f = h5::File::Create(dir.file("t.h5"));
    std::vector<std::uint32_t> h = {4000000000u, 1, 2, 3, 4, 5};
    ASSERT_TRUE(f->Write("H", {3, 2}, h).ok());  // (T, Si) without H_format: inferred from the rank
    std::vector<double> s = {0, 0, 0, 0.1, 0, 0}, l = {0, 0, 0};
    ASSERT_TRUE(f->Write("sensor_grid_xyz", {2, 3}, s).ok());
    ASSERT_TRUE(f->Write("laser_grid_xyz", {1, 3}, l).ok());
    ASSERT_TRUE(f->WriteScalar("delta_t", 0.001).ok());
  }
  auto c = ReadCapture(dir.file("t.h5"));
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  ASSERT_TRUE(c->has_raw_counts());
  EXPECT_EQ(c->raw_counts[0], 4000000000u);
  EXPECT_EQ(c->raw_counts[1], 2u);  // measurement 0, bin 1 = H[1][0]
}

// ---- tal-only writing (WriteCaptureOptions::tal_only)

// The top-level names of an HDF5 file, sorted.
std::vector<std::string> TopLevelKeys(const std::string& path) {
  auto f = h5::File::OpenReadOnly(path);
  EXPECT_TRUE(f.ok());
  hid_t root = H5Gopen2(f->id(), "/", H5P_DEFAULT);
  H5G_info_t info;
  H5Gget_info(root, &info);
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    char name[256] = {};
    H5Lget_name_by_idx(root, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof(name), H5P_DEFAULT);
    names.push_back(name);
  }
  H5Gclose(root);
  std::sort(names.begin(), names.end());
  return names;
}

// NLOSCaptureData's fields between _start and _end (tal/io/capture_data.py): its reader raises
// "raw_data contains unknown key" for any other top-level name.
const std::vector<std::string> kTalKeys = {"H",
                                           "H_format",
                                           "sensor_xyz",
                                           "sensor_grid_xyz",
                                           "sensor_grid_normals",
                                           "sensor_grid_format",
                                           "laser_xyz",
                                           "laser_grid_xyz",
                                           "laser_grid_normals",
                                           "laser_grid_format",
                                           "volume_format",
                                           "delta_t",
                                           "t_start",
                                           "t_accounts_first_and_last_bounces",
                                           "scene_info"};

void ExpectSameTalPart(const Capture& a, const Capture& b) {
  ExpectSameGeometry(a, b);
  // Through tal's metres of optical path: equal up to the rounding of * c / c.
  EXPECT_NEAR(a.time.bin_width_s, b.time.bin_width_s, 1e-12 * a.time.bin_width_s);
  EXPECT_NEAR(a.time.start_s, b.time.start_s, 1e-12 * std::abs(a.time.start_s));
  EXPECT_EQ(a.time.includes_wall_legs, b.time.includes_wall_legs);
  EXPECT_EQ(a.histograms, b.histograms);
  EXPECT_EQ(a.scene_info, b.scene_info);
}

class TalOnlyWrite : public ::testing::TestWithParam<ScanLayout> {};

TEST_P(TalOnlyWrite, HasExactlyTalsKeysAndReadsBackHGeometryAndTime) {
  TempDir dir;
  const Capture c = FullCapture(GetParam());  // float histograms that differ from the raw counts
  const std::string path = dir.file("tal.h5");
  ASSERT_TRUE(WriteCapture(c, path, WriteCaptureOptions{.tal_only = true}).ok());
  std::vector<std::string> expected(kTalKeys.begin(), kTalKeys.end());
  expected.erase(std::find(expected.begin(), expected.end(), "volume_format"));  // deprecated in tal
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(TopLevelKeys(path), expected);
  EXPECT_EQ(*DetectCaptureFormat(path), "tal");
  {
    auto f = h5::File::OpenReadOnly(path);
    auto info = f->Info("H");
    ASSERT_TRUE(info.ok());
    EXPECT_EQ(info->type_class, H5T_FLOAT);
  }
  auto back = ReadCapture(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameTalPart(c, *back);
  EXPECT_FALSE(back->has_raw_counts());  // they differ from H: only in the native file
  EXPECT_FALSE(back->sensor_model.has_value());
}

INSTANTIATE_TEST_SUITE_P(Layouts, TalOnlyWrite,
                         ::testing::Values(ScanLayout::kConfocalGrid, ScanLayout::kSingleLaserGrid,
                                           ScanLayout::kLaserSensorGrids, ScanLayout::kSensorList,
                                           ScanLayout::kPairList));

TEST(TalOnlyFile, CountsEqualToTheHistogramsAreWrittenAsIntegerH) {
  TempDir dir;
  Capture c = FullCapture(ScanLayout::kConfocalGrid);
  c.raw_counts[5] = 4000000000u;  // exact as float32 too
  c.HistogramsFromRawCounts();
  const std::string path = dir.file("tal.h5");
  ASSERT_TRUE(WriteCapture(c, path, WriteCaptureOptions{.tal_only = true}).ok());
  {
    auto f = h5::File::OpenReadOnly(path);
    EXPECT_FALSE(f->Has("umbra"));
    auto info = f->Info("H");
    ASSERT_TRUE(info.ok());
    EXPECT_EQ(info->type_class, H5T_INTEGER);
  }
  auto back = ReadCapture(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameTalPart(c, *back);
  EXPECT_EQ(back->raw_counts, c.raw_counts);
}

TEST(NativeFile, HoldsOnlyTalsTopLevelKeysWithUmbrasDataInAttributes) {
  TempDir dir;
  for (ScanLayout layout : {ScanLayout::kConfocalGrid, ScanLayout::kSensorList, ScanLayout::kPairList}) {
    const std::string path = dir.file(std::string(ScanLayoutName(layout)) + ".h5");
    ASSERT_TRUE(WriteCapture(FullCapture(layout), path).ok());
    for (const std::string& key : TopLevelKeys(path))
      EXPECT_NE(std::find(kTalKeys.begin(), kTalKeys.end(), key), kTalKeys.end()) << key << " in " << path;
    EXPECT_EQ(*DetectCaptureFormat(path), "native");
    auto f = h5::File::OpenReadOnly(path);
    auto text = f->ReadStringAttribute("/", "umbra");
    ASSERT_TRUE(text.ok()) << text.status().ToString();
    const auto j = nlohmann::json::parse(*text);
    EXPECT_EQ(j["format_version"], 2);
    EXPECT_EQ(j["geometry"]["layout"], ScanLayoutName(layout));
    EXPECT_EQ(j["sensor_model"]["dead_time_ns"], 77.5);
    EXPECT_TRUE(f->HasAttribute("/", "umbra_acquisition_order"));
    EXPECT_TRUE(f->HasAttribute("/", "umbra_auxiliary:voltages"));
  }
}

// H's dataset creation properties: chunked, with the shuffle and deflate filters.
std::vector<H5Z_filter_t> Filters(const std::string& path, const char* dataset) {
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  hid_t d = H5Dopen2(f, dataset, H5P_DEFAULT);
  hid_t plist = H5Dget_create_plist(d);
  std::vector<H5Z_filter_t> filters;
  EXPECT_EQ(H5Pget_layout(plist), H5D_CHUNKED);
  for (int i = 0; i < H5Pget_nfilters(plist); ++i) {
    unsigned flags = 0;
    size_t n = 0;
    filters.push_back(H5Pget_filter2(plist, i, &flags, &n, nullptr, 0, nullptr, nullptr));
  }
  H5Pclose(plist);
  H5Dclose(d);
  H5Fclose(f);
  return filters;
}

TEST(NativeFile, CountsAreStoredOnceAsCompressedIntegerH) {
  TempDir dir;
  Capture c = FullCapture(ScanLayout::kConfocalGrid);
  c.HistogramsFromRawCounts();  // histograms = counts: H alone holds them
  const std::string path = dir.file("c.h5");
  ASSERT_TRUE(WriteCapture(c, path).ok());
  auto f = h5::File::OpenReadOnly(path);
  EXPECT_EQ(f->Info("H")->type_class, H5T_INTEGER);
  EXPECT_FALSE(f->HasAttribute("/", "umbra_raw_counts"));
  EXPECT_EQ(Filters(path, "H"), (std::vector<H5Z_filter_t>{H5Z_FILTER_SHUFFLE, H5Z_FILTER_DEFLATE}));
  auto back = ReadCapture(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameCapture(c, *back);
}

TEST(NativeFile, ExpectedCountsAreFloatH) {
  TempDir dir;
  Capture c = FullCapture(ScanLayout::kSingleLaserGrid);
  c.raw_counts.clear();
  ASSERT_TRUE(WriteCapture(c, dir.file("c.h5")).ok());
  auto f = h5::File::OpenReadOnly(dir.file("c.h5"));
  EXPECT_EQ(f->Info("H")->type_class, H5T_FLOAT);
  EXPECT_FALSE(f->HasAttribute("/", "umbra_raw_counts"));
}

// An all-zero capture compresses best; it must stay within the readers' decompression-bomb limit.
TEST(NativeFile, AllZeroCaptureReadsBackWithinTheExpansionLimit) {
  TempDir dir;
  Capture c = Capture::Zeros(ScanGeometry::ConfocalGrid({64, 64}, 1.0), TimeAxis{1024, 16e-12, 0.0, false});
  c.raw_counts.assign(c.histograms.size(), 0);
  ASSERT_TRUE(WriteCapture(c, dir.file("z.h5")).ok());
  auto back = ReadCapture(dir.file("z.h5"));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->raw_counts, c.raw_counts);
}

// Format 1 (Umbra before the tal-compatible file): written by that writer from FullCapture, checked in.
class LegacyNativeFile : public ::testing::TestWithParam<std::pair<ScanLayout, const char*>> {};

TEST_P(LegacyNativeFile, StillReadsBitExact) {
  const std::string path = std::string(UMBRA_TEST_DATA_DIR) + "/" + GetParam().second;
  auto back = ReadCapture(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameCapture(FullCapture(GetParam().first), *back);
  EXPECT_EQ(*DetectCaptureFormat(path), "native");
}

INSTANTIATE_TEST_SUITE_P(Fixtures, LegacyNativeFile,
                         ::testing::Values(std::pair{ScanLayout::kConfocalGrid,
                                                     "legacy_native_v1_confocal.h5"},
                                           std::pair{ScanLayout::kPairList, "legacy_native_v1_pairs.h5"}));

// A (T, Si) pair list as tal writes it reads as a list and is written back as one.
TEST(TalRead, PairListStaysAList) {
  TempDir dir;
  WriteTalStyle(dir.file("pairs.h5"), 3, {4, 6}, {6}, {6}, false);
  auto c = ReadCapture(dir.file("pairs.h5"));
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->geometry.layout, ScanLayout::kPairList);
  ASSERT_TRUE(WriteCapture(*c, dir.file("back.h5")).ok());
  hid_t f = H5Fopen(dir.file("back.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_EQ(EnumMemberName(f, "H_format"), "T_Si");
  EXPECT_EQ(DatasetShape(dir.file("back.h5"), "H"), (std::vector<hsize_t>{4, 6}));
  EXPECT_EQ(DatasetShape(dir.file("back.h5"), "laser_grid_xyz"), (std::vector<hsize_t>{6, 3}));
  H5Fclose(f);
  auto again = ReadCapture(dir.file("back.h5"));
  ASSERT_TRUE(again.ok());
  ExpectSameCapture(*c, *again);
}

}  // namespace
}  // namespace umbra
