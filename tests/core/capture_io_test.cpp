// Native/tal round trips, the tal layout on disk, the foreign readers (Zaragoza, phasor field: files made
// here with HDF5 and libmatio), the real LCT and galvo recordings, and bad input of every kind.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <matio.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/capture_io.h"
#include "core/internal/hdf5_file.h"
#include "core/mat_file.h"
#include "core/units.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

// A capture with every optional part filled in, for `layout`.
Capture FullCapture(ScanLayout layout) {
  ScanGeometry g;
  switch (layout) {
    case ScanLayout::kConfocalGrid:
      g = ScanGeometry::ConfocalGrid({3, 2}, 0.5);
      break;
    case ScanLayout::kSingleLaserGrid:
      g = ScanGeometry::SingleLaserGrid({0.1, -0.2, 0.0}, {2, 3}, 0.4);
      break;
    case ScanLayout::kLaserSensorGrids:
      g = ScanGeometry::LaserSensorGrids({2, 2}, 0.3, {3, 2}, 0.6);
      break;
    case ScanLayout::kSensorList:
      g = ScanGeometry::SingleLaserGrid({0.0, 0.0, 0.0}, {5, 1}, 1.0);
      g.layout = ScanLayout::kSensorList;
      break;
    case ScanLayout::kPairList:
      g = ScanGeometry::ConfocalGrid({2, 3}, 0.5);
      g.layout = ScanLayout::kPairList;
      for (auto& p : g.laser_points) p += Eigen::Vector3d(0.05, 0.01, 0.0);
      break;
  }
  g.laser_origin = {0.3, -0.1, 1.2};
  g.sensor_origin = {-0.2, 0.1, 1.1};
  g.sensor_normals[0] = Eigen::Vector3d(0.1, 0.0, 1.0).normalized();
  Capture c = Capture::Zeros(g, TimeAxis{7, 4.1e-12, 1.3e-9, true});
  c.raw_counts.resize(c.histograms.size());
  for (size_t i = 0; i < c.raw_counts.size(); ++i)
    c.raw_counts[i] = static_cast<std::uint32_t>((i * 2654435761u) % 1000);
  for (size_t i = 0; i < c.histograms.size(); ++i)
    c.histograms[i] = 0.37f * static_cast<float>(c.raw_counts[i]) + 0.1f;
  SensorModel model;
  model.dead_time_ns = 77.5;
  model.irf.sigma_ps = 31.25;
  c.sensor_model = model;
  for (int m = c.num_measurements() - 1; m >= 0; --m) c.acquisition_order.push_back(m);
  c.auxiliary["voltages"] = AuxiliaryArray{{static_cast<size_t>(c.num_measurements()), 2},
                                           std::vector<double>(2 * c.num_measurements(), 0.625)};
  c.scene_info = "original_format: TEST\nvolume: {size: [1, 2, 3]}\n";
  c.provenance = {{"software", "umbra test"}, {"seed", 42}};
  return c;
}

// The geometry (bit-exact) and the number of bins.
void ExpectSameGeometry(const Capture& a, const Capture& b) {
  EXPECT_EQ(a.geometry.layout, b.geometry.layout);
  EXPECT_EQ(a.geometry.laser_grid, b.geometry.laser_grid);
  EXPECT_EQ(a.geometry.sensor_grid, b.geometry.sensor_grid);
  EXPECT_EQ(a.geometry.laser_points, b.geometry.laser_points);
  EXPECT_EQ(a.geometry.sensor_points, b.geometry.sensor_points);
  EXPECT_EQ(a.geometry.laser_normals, b.geometry.laser_normals);
  EXPECT_EQ(a.geometry.sensor_normals, b.geometry.sensor_normals);
  EXPECT_EQ(a.geometry.laser_origin, b.geometry.laser_origin);
  EXPECT_EQ(a.geometry.sensor_origin, b.geometry.sensor_origin);
  EXPECT_EQ(a.time.bins, b.time.bins);
}

void ExpectSameCapture(const Capture& a, const Capture& b) {
  ExpectSameGeometry(a, b);
  EXPECT_EQ(a.time.bin_width_s, b.time.bin_width_s);  // bit-exact, not near
  EXPECT_EQ(a.time.start_s, b.time.start_s);
  EXPECT_EQ(a.time.includes_wall_legs, b.time.includes_wall_legs);
  EXPECT_EQ(a.histograms, b.histograms);
  EXPECT_EQ(a.raw_counts, b.raw_counts);
  ASSERT_EQ(a.sensor_model.has_value(), b.sensor_model.has_value());
  if (a.sensor_model) {
    EXPECT_EQ(SensorModelToJson(*a.sensor_model), SensorModelToJson(*b.sensor_model));
  }
  EXPECT_EQ(a.acquisition_order, b.acquisition_order);
  ASSERT_EQ(a.auxiliary.size(), b.auxiliary.size());
  for (const auto& [name, arr] : a.auxiliary) {
    ASSERT_TRUE(b.auxiliary.count(name)) << name;
    EXPECT_EQ(arr.shape, b.auxiliary.at(name).shape);
    EXPECT_EQ(arr.values, b.auxiliary.at(name).values);
  }
  EXPECT_EQ(a.scene_info, b.scene_info);
  EXPECT_EQ(a.provenance, b.provenance);
}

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

std::vector<hsize_t> DatasetShape(hid_t file, const char* dataset) {
  hid_t d = H5Dopen2(file, dataset, H5P_DEFAULT);
  hid_t s = H5Dget_space(d);
  std::vector<hsize_t> dims(H5Sget_simple_extent_ndims(s));
  H5Sget_simple_extent_dims(s, dims.data(), nullptr);
  H5Sclose(s);
  H5Dclose(d);
  return dims;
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
  EXPECT_EQ(DatasetShape(f, "H"), (std::vector<hsize_t>{7, 2, 2, 3, 2}));
  EXPECT_EQ(DatasetShape(f, "sensor_grid_xyz"), (std::vector<hsize_t>{3, 2, 3}));
  EXPECT_EQ(DatasetShape(f, "laser_grid_normals"), (std::vector<hsize_t>{2, 2, 3}));
  EXPECT_EQ(DatasetShape(f, "umbra/raw_counts"), (std::vector<hsize_t>{7, 2, 2, 3, 2}));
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
  EXPECT_EQ(DatasetShape(f, "laser_grid_xyz"), DatasetShape(f, "sensor_grid_xyz"));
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

TEST(TalOnlyFile, DefaultStillWritesTheUmbraGroup) {
  TempDir dir;
  ASSERT_TRUE(WriteCapture(FullCapture(ScanLayout::kConfocalGrid), dir.file("n.h5"), {}).ok());
  const auto keys = TopLevelKeys(dir.file("n.h5"));
  EXPECT_NE(std::find(keys.begin(), keys.end(), "umbra"), keys.end());
  EXPECT_EQ(*DetectCaptureFormat(dir.file("n.h5")), "native");
}

// ---- Zaragoza
// ----------------------------------------------------------------------------------------------

void WriteZaragoza(const std::string& path, bool column_major, bool with_attribute) {
  // Logical row-major data (Sx=3, Sy=2, bounces=2, T=4, colours=1), value = 1000*sx + 100*sy + 10*b + t.
  const size_t sx = 4, sy = 2, nb = 2, nt = 4;
  std::vector<float> data(sx * sy * nb * nt);
  std::vector<hsize_t> shape = {sx, sy, nb, nt, 1};
  for (size_t a = 0; a < sx; ++a)
    for (size_t b = 0; b < sy; ++b)
      for (size_t k = 0; k < nb; ++k)
        for (size_t t = 0; t < nt; ++t) {
          const size_t row = (((a * sy + b) * nb + k) * nt + t);
          const size_t col = a + sx * (b + sy * (k + nb * t));
          data[column_major ? col : row] = static_cast<float>(1000 * a + 100 * b + 10 * k + t);
        }
  std::vector<float> grid(sx * sy * 3);
  for (size_t a = 0; a < sx; ++a)
    for (size_t b = 0; b < sy; ++b)
      for (size_t k = 0; k < 3; ++k) {
        const float v = k == 0 ? 0.1f * a : k == 1 ? 0.2f * b : 0.0f;
        grid[column_major ? a + sx * (b + sy * k) : (a * sy + b) * 3 + k] = v;
      }
  auto f = h5::File::Create(path);
  if (column_major) std::reverse(shape.begin(), shape.end());
  ASSERT_TRUE(f->Write("data", shape, data).ok());
  std::vector<hsize_t> gshape = {sx, sy, 3};
  if (column_major) std::reverse(gshape.begin(), gshape.end());
  ASSERT_TRUE(f->Write("cameraGridPositions", gshape, grid).ok());
  ASSERT_TRUE(f->Write("laserGridPositions", gshape, grid).ok());
  const std::vector<float> origin = {0.0f, 0.5f, -1.0f};
  ASSERT_TRUE(f->Write("cameraPosition", {3}, origin).ok());
  ASSERT_TRUE(f->Write("laserPosition", {3}, origin).ok());
  ASSERT_TRUE(f->WriteScalar("deltaT", 0.0012).ok());
  ASSERT_TRUE(f->WriteScalar("t0", 1.5).ok());
  ASSERT_TRUE(f->WriteScalar("isConfocal", 1).ok());
  if (with_attribute) {
    ASSERT_TRUE(f->WriteStringAttribute("/", "data order", column_major ? "column-major" : "row-major").ok());
  }
}

TEST(ZaragozaRead, BothAxisOrdersGiveTheSameCapture) {
  TempDir dir;
  for (bool column_major : {false, true})
    for (bool attribute : {true, false}) {
      SCOPED_TRACE(::testing::Message() << "column_major " << column_major << " attribute " << attribute);
      const std::string path = dir.file("z.hdf5");
      WriteZaragoza(path, column_major, attribute);
      auto c = ReadCapture(path);
      ASSERT_TRUE(c.ok()) << c.status().ToString();
      EXPECT_EQ(*DetectCaptureFormat(path), "zaragoza");
      EXPECT_EQ(c->geometry.layout, ScanLayout::kConfocalGrid);
      EXPECT_EQ(c->geometry.sensor_grid, (GridSize{4, 2}));
      EXPECT_TRUE(c->time.includes_wall_legs);
      EXPECT_NEAR(c->time.path_start_m(), 1.5, 1e-12);
      EXPECT_NEAR(c->time.bin_width_m(), 0.0012, 1e-15);
      // Measurement (sx=2, sy=1) = 5: bounces summed: (2100 + t) + (2110 + t).
      EXPECT_FLOAT_EQ(c->histogram(5)[3], 2100 + 3 + 2110 + 3);
      EXPECT_NEAR(c->geometry.sensor_points[5].x(), 0.2, 1e-6);
      EXPECT_NEAR(c->geometry.sensor_points[5].y(), 0.2, 1e-6);
      fs::remove(path);
    }
}

// ---- Phasor field .mat
// -------------------------------------------------------------------------------------

// dataset.data [N][T] (MATLAB), laserPos [N][3], cameraPos [1][3], deltat, t0, t = T.
void WritePhasorV5(const std::string& path, double unit_scale, bool include_t0 = true) {
  const size_t n = 4, nt = 6;
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  ASSERT_NE(mat, nullptr);
  std::vector<const char*> fields = {"data", "t", "deltat", "laserPos", "cameraPos"};
  if (include_t0) fields.push_back("t0");
  size_t one[2] = {1, 1};
  matvar_t* s = Mat_VarCreateStruct("dataset", 2, one, fields.data(), static_cast<unsigned>(fields.size()));
  std::vector<double> data(n * nt), laser(n * 3), camera = {0.1 * unit_scale, 0.0, 0.0};
  for (size_t p = 0; p < n; ++p)
    for (size_t t = 0; t < nt; ++t) data[p + n * t] = static_cast<double>(10 * p + t);
  for (size_t p = 0; p < n; ++p) {
    laser[p] = -0.5 * unit_scale + 0.25 * unit_scale * p;
    laser[p + n] = 0.1 * unit_scale;
    laser[p + 2 * n] = 0;
  }
  double t = nt, deltat = 0.003 * unit_scale, t0 = 0.5 * unit_scale;
  size_t dd[2] = {n, nt}, ld[2] = {n, 3}, cd[2] = {1, 3};
  auto add = [&](const char* name, size_t* dims, double* values) {
    Mat_VarSetStructFieldByName(s, name, 0,
                                Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, values, 0));
  };
  add("data", dd, data.data());
  add("t", one, &t);
  add("deltat", one, &deltat);
  if (include_t0) add("t0", one, &t0);
  add("laserPos", ld, laser.data());
  add("cameraPos", cd, camera.data());
  ASSERT_EQ(Mat_VarWrite(mat, s, MAT_COMPRESSION_NONE), 0);
  Mat_VarFree(s);
  Mat_Close(mat);
}

TEST(PhasorRead, MetresAndCentimetresAreDetected) {
  TempDir dir;
  for (double scale : {1.0, 100.0}) {
    const std::string path = dir.file(scale == 1.0 ? "m.mat" : "cm.mat");
    WritePhasorV5(path, scale);
    auto c = ReadCapture(path);
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    EXPECT_EQ(*DetectCaptureFormat(path), "phasor_mat");
    EXPECT_EQ(c->geometry.layout, ScanLayout::kSensorList);
    EXPECT_EQ(c->num_measurements(), 4);
    EXPECT_EQ(c->time.bins, 6);
    EXPECT_NEAR(c->geometry.sensor_points[3].x(), 0.25, 1e-12);  // metres either way
    EXPECT_NEAR(c->geometry.laser_points[0].x(), 0.1, 1e-12);
    EXPECT_NEAR(c->time.bin_width_m(), 0.003, 1e-12);
    EXPECT_NEAR(c->time.path_start_m(), 0.5, 1e-12);
    EXPECT_EQ(c->provenance["length_unit"], scale == 1.0 ? "m" : "cm");
    ASSERT_TRUE(c->has_raw_counts());
    EXPECT_EQ(c->raw_counts[2 * 6 + 5], 25u);  // point 2, bin 5
  }
  // Stated unit wins over detection.
  CaptureReadOptions cm;
  cm.length_unit = "cm";
  auto forced = ReadCapture(dir.file("m.mat"), cm);
  ASSERT_TRUE(forced.ok());
  EXPECT_NEAR(forced->geometry.sensor_points[3].x(), 0.0025, 1e-12);
}

// ---- MATLAB v7.3 written with the HDF5 C API (LCT layout)
// --------------------------------------------------

void WriteLctV73(const std::string& path, const std::vector<hsize_t>& matlab_dims,
                 const char* cls = "uint16") {
  auto f = h5::File::Create(path);
  ASSERT_TRUE(f.ok());
  size_t n = 1;
  for (hsize_t d : matlab_dims) n *= d;
  std::vector<std::uint16_t> values(n);
  for (size_t i = 0; i < n; ++i) values[i] = static_cast<std::uint16_t>(i % 251);
  std::vector<hsize_t> h5dims(matlab_dims.rbegin(), matlab_dims.rend());
  ASSERT_TRUE(f->Write("rect_data", h5dims, values).ok());
  ASSERT_TRUE(f->WriteStringAttribute("rect_data", "MATLAB_class", cls).ok());
  const double width = 0.25;
  ASSERT_TRUE(f->Write("width", {1, 1}, &width).ok());
  ASSERT_TRUE(f->WriteStringAttribute("width", "MATLAB_class", "double").ok());
}

TEST(LctRead, V73ThroughHdf5MapsDim1ToXAndDim2ToYDown) {
  TempDir dir;
  const std::string path = dir.file("lct73.mat");
  WriteLctV73(path, {4, 3, 5});
  auto c = ReadCapture(path);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->geometry.sensor_grid, (GridSize{4, 3}));
  EXPECT_EQ(c->time.bins, 5);
  EXPECT_NEAR(c->geometry.sensor_points[0].x(), -0.25 + 0.5 / 8, 1e-12);
  // measurement (ix, iy) holds rect_data(ix, ny-1-iy, t), column-major values i + 4 (j + 3 t).
  const int ix = 2, iy = 0, t = 4;
  EXPECT_EQ(c->raw_counts[(ix * 3 + iy) * 5 + t],
            static_cast<std::uint32_t>((ix + 4 * ((3 - 1 - iy) + 3 * t)) % 251));
  CaptureReadOptions o;
  o.bin_width_ps = 16;
  auto c16 = ReadCapture(path, o);
  ASSERT_TRUE(c16.ok());
  EXPECT_DOUBLE_EQ(c16->time.bin_width_s, 16e-12);
}

// ---- Real recordings
// ---------------------------------------------------------------------------------------

TEST(RealLct, ExitSignShapesWidthTimeAxisAndExactCounts) {
  UMBRA_REQUIRE_SHARED_DATA("lct/data_exit_sign.mat");
  const std::string path = testing::SharedDataPath("lct/data_exit_sign.mat");
  auto c = ReadCapture(path);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->geometry.layout, ScanLayout::kConfocalGrid);
  EXPECT_EQ(c->geometry.sensor_grid, (GridSize{64, 64}));
  EXPECT_EQ(c->time.bins, 2048);
  EXPECT_DOUBLE_EQ(c->time.bin_width_s, 4e-12);
  EXPECT_EQ(c->time.start_s, 0.0);
  EXPECT_FALSE(c->time.includes_wall_legs);
  // width 0.40 is half the side: centres span +-(0.4 - 0.8/128).
  EXPECT_NEAR(c->geometry.sensor_points.front().x(), -0.39375, 1e-12);
  EXPECT_NEAR(c->geometry.sensor_points.back().y(), 0.39375, 1e-12);
  ASSERT_TRUE(c->has_raw_counts());
  auto raw = ReadMatArray(path, "rect_data");
  ASSERT_TRUE(raw.ok());
  for (int ix : {0, 17, 63})
    for (int iy : {0, 40, 63})
      for (int t : {0, 333, 2047}) {
        const int m = ix * 64 + iy;
        EXPECT_EQ(c->raw_counts[static_cast<size_t>(m) * 2048 + t],
                  static_cast<std::uint32_t>(raw->at(ix, 63 - iy, t)));
        EXPECT_EQ(c->histograms[static_cast<size_t>(m) * 2048 + t],
                  static_cast<float>(raw->at(ix, 63 - iy, t)));
      }
}

TEST(RealLct, ResolutionChartHasItsWidth) {
  const std::pair<const char*, double> kFiles[] = {{"lct/data_resolution_chart_40cm.mat", 0.20}};
  for (const auto& [file, width] : kFiles) {
    UMBRA_REQUIRE_SHARED_DATA(file);
    auto c = ReadCapture(testing::SharedDataPath(file));
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    EXPECT_NEAR(c->provenance["wall_size_m"].get<double>(), 2 * width, 1e-12);
    EXPECT_NEAR(c->geometry.sensor_points.back().x(), width - width / 64, 1e-12);
    EXPECT_EQ(c->time.bins, 2048);
  }
}

TEST(RealGalvo, FolderIsAPairListInSerpentineOrderWithExactCounts) {
  UMBRA_REQUIRE_SHARED_DATA("galvo-nonconfocal/data_tuan.mat");
  const std::string folder = testing::SharedDataPath("galvo-nonconfocal");
  auto c = ReadCapture(folder);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(*DetectCaptureFormat(folder), "galvo_nonconfocal");
  EXPECT_EQ(c->geometry.layout, ScanLayout::kPairList);
  EXPECT_EQ(c->num_measurements(), 4096);
  EXPECT_EQ(c->time.bins, 1024);
  EXPECT_DOUBLE_EQ(c->time.bin_width_s, 32e-12);
  EXPECT_TRUE(c->time.includes_wall_legs);
  EXPECT_NEAR(c->time.start_s, 436 * 32e-12, 1e-20);
  ASSERT_EQ(c->acquisition_order.size(), 4096u);
  // Step 64 is row 1 scanned backwards: column 63 first. Row i runs along -y, column j along +x.
  auto m_of = [](int i, int j) { return j * 64 + (63 - i); };
  EXPECT_EQ(c->acquisition_order[0], m_of(0, 0));
  EXPECT_EQ(c->acquisition_order[63], m_of(0, 63));
  EXPECT_EQ(c->acquisition_order[64], m_of(1, 63));
  EXPECT_EQ(c->acquisition_order[127], m_of(1, 0));
  auto counts = ReadMatArray(folder + "/data_tuan.mat", "counts");
  auto lp = ReadMatArray(folder + "/laserpoints.mat", "laserpoints");
  auto dp = ReadMatArray(folder + "/detectpoints.mat", "detectpoints");
  auto vl = ReadMatArray(folder + "/v_laser.mat", "XY_real2");
  ASSERT_TRUE(counts.ok() && lp.ok() && dp.ok() && vl.ok());
  for (int k : {0, 64, 65, 2000, 4095}) {
    const int m = c->acquisition_order[k];
    for (int b : {0, 67, 1023})
      EXPECT_EQ(c->raw_counts[static_cast<size_t>(m) * 1024 + b],
                static_cast<std::uint32_t>(counts->at(k, b)));
    EXPECT_EQ(c->auxiliary.at("galvo_voltage_laser_V").values[2 * m + 1], vl->at(1, k));
  }
  // Geometry: measurement m_of(i, j) has laserpoints(i, j, :) and detectpoints(i, j, :).
  EXPECT_EQ(c->geometry.laser_points[m_of(5, 9)].y(), lp->at(5, 9, 1));
  EXPECT_EQ(c->geometry.sensor_points[m_of(5, 9)].x(), dp->at(5, 9, 0));
  EXPECT_LT(c->geometry.sensor_points[m_of(0, 0)].x(), c->geometry.sensor_points[m_of(0, 63)].x());
  EXPECT_GT(c->geometry.sensor_points[m_of(0, 0)].y(), c->geometry.sensor_points[m_of(63, 0)].y());
  EXPECT_EQ(c->provenance["order"], "serpentine");
  // The galvos sit in front of the wall (z > 0), and the direct return of each laser point lies at its
  // distance: (peak1 + delta_p) bins of 32 ps is the round trip (voltage2coor1.py, with c = 3e8 there).
  EXPECT_GT(c->geometry.laser_origin.z(), 1.0);
  for (int m : {0, 1000, 4095}) {
    const double round_trip = 2 * (c->geometry.laser_points[m] - c->geometry.laser_origin).norm();
    const double peak1 = c->auxiliary.at("peak1_bin").values[m];
    EXPECT_NEAR(round_trip, c->time.path_start_m() + peak1 * c->time.bin_width_m(), 0.02) << m;
  }
  // Native round trip keeps all of it.
  TempDir dir;
  ASSERT_TRUE(WriteCapture(*c, dir.file("g.h5")).ok());
  auto back = ReadCapture(dir.file("g.h5"));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameCapture(*c, *back);
}

// ---- Bad input -------------------------------------------------------------------------------------------

void ExpectError(const Result<Capture>& r, const std::string& file, const std::string& words) {
  ASSERT_FALSE(r.ok()) << "expected an error for " << file;
  const std::string& m = r.status().message();
  EXPECT_NE(m.find(file), std::string::npos) << m;
  EXPECT_NE(m.find(words), std::string::npos) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << "one line: " << m;
}

void CopyTruncated(const std::string& from, const std::string& to, double fraction) {
  std::ifstream in(from, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(to, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size() * fraction));
}

TEST(CaptureBadInput, MissingEmptyUnknownAndPtu) {
  TempDir dir;
  ExpectError(ReadCapture(dir.file("nope.h5")), "nope.h5", "not found");
  testing::WriteTextFile(dir.file("empty.h5"), "");
  ExpectError(ReadCapture(dir.file("empty.h5")), "empty.h5", "empty");
  testing::WriteTextFile(dir.file("text.h5"), "hello, I am not a capture");
  ExpectError(ReadCapture(dir.file("text.h5")), "text.h5", "unknown capture format");
  testing::WriteTextFile(dir.file("p.ptu"), std::string("PQTTTR\0\0rest", 12));
  ExpectError(ReadCapture(dir.file("p.ptu")), "p.ptu", "PTU");
  ExpectError(ReadCapture(dir.path()), dir.path(), "not a known capture");
  CaptureReadOptions bad;
  bad.length_unit = "mm";
  EXPECT_FALSE(ReadCapture(dir.file("x"), bad).ok());
}

TEST(CaptureBadInput, TruncatedNativeAndRealMatFiles) {
  TempDir dir;
  ASSERT_TRUE(WriteCapture(FullCapture(ScanLayout::kConfocalGrid), dir.file("c.h5")).ok());
  for (double fraction : {0.5, 0.9}) {
    CopyTruncated(dir.file("c.h5"), dir.file("cut.h5"), fraction);
    ExpectError(ReadCapture(dir.file("cut.h5")), "cut.h5", "");
  }
  if (!testing::SharedDataPath("lct/data_s_u.mat").empty()) {
    for (double fraction : {0.3, 0.95}) {
      CopyTruncated(testing::SharedDataPath("lct/data_s_u.mat"), dir.file("cut.mat"), fraction);
      ExpectError(ReadCapture(dir.file("cut.mat")), "cut.mat", "");
    }
  }
  if (!testing::SharedDataPath("irf/jitter.mat").empty()) {
    CopyTruncated(testing::SharedDataPath("irf/jitter.mat"), dir.file("cut73.mat"), 0.6);
    ExpectError(ReadCapture(dir.file("cut73.mat")), "cut73.mat", "");
  }
}

// Native files with one thing wrong: each error names the dataset.
TEST(CaptureBadInput, WrongTypesShapesAndMissingFields) {
  TempDir dir;
  const std::string good = dir.file("good.h5");
  ASSERT_TRUE(WriteCapture(FullCapture(ScanLayout::kConfocalGrid), good).ok());
  struct Case {
    const char* name;
    std::function<void(hid_t)> damage;
    const char* expect;
  };
  auto replace_with_string = [](const char* ds) {
    return [ds](hid_t f) {
      H5Ldelete(f, ds, H5P_DEFAULT);
      hid_t t = H5Tcopy(H5T_C_S1);
      H5Tset_size(t, 4);
      hid_t s = H5Screate(H5S_SCALAR);
      hid_t d = H5Dcreate2(f, ds, t, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, "abc");
      H5Dclose(d);
      H5Sclose(s);
      H5Tclose(t);
    };
  };
  auto replace_with_floats = [](const char* ds, std::vector<hsize_t> shape) {
    return [ds, shape](hid_t f) {
      H5Ldelete(f, ds, H5P_DEFAULT);
      size_t n = 1;
      for (hsize_t x : shape) n *= x;
      std::vector<double> v(n, 1.0);
      hid_t s = shape.empty() ? H5Screate(H5S_SCALAR)
                              : H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr);
      hid_t d = H5Dcreate2(f, ds, H5T_NATIVE_DOUBLE, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
      H5Dclose(d);
      H5Sclose(s);
    };
  };
  auto replace_with_scalar = [](const char* ds, double value) {
    return [ds, value](hid_t f) {
      H5Ldelete(f, ds, H5P_DEFAULT);
      hid_t s = H5Screate(H5S_SCALAR);
      hid_t d = H5Dcreate2(f, ds, H5T_NATIVE_DOUBLE, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &value);
      H5Dclose(d);
      H5Sclose(s);
    };
  };
  const std::vector<Case> cases = {
      {"H string", replace_with_string("H"), "'H'"},
      {"H_format huge", replace_with_scalar("H_format", 1e300), "'H_format'"},
      {"H_format NaN", replace_with_scalar("H_format", std::nan("")), "'H_format'"},
      {"H_format fraction", replace_with_scalar("H_format", 1.5), "'H_format'"},
      {"H rank 4", replace_with_floats("H", {7, 3, 2, 1}), "'H'"},
      {"H wrong shape", replace_with_floats("H", {7, 2, 3}), "'H'"},
      {"delta_t missing", [](hid_t f) { H5Ldelete(f, "delta_t", H5P_DEFAULT); }, "'delta_t'"},
      {"delta_t array", replace_with_floats("delta_t", {3}), "'delta_t'"},
      {"delta_t string", replace_with_string("delta_t"), "'delta_t'"},
      {"grid missing", [](hid_t f) { H5Ldelete(f, "sensor_grid_xyz", H5P_DEFAULT); }, "'sensor_grid_xyz'"},
      {"grid not 3-vectors", replace_with_floats("sensor_grid_xyz", {3, 2, 2}), "'sensor_grid_xyz'"},
      {"grid wrong count", replace_with_floats("sensor_grid_xyz", {2, 2, 3}), "'sensor_grid_xyz'"},
      {"normals wrong count", replace_with_floats("laser_grid_normals", {5, 3}), "'laser_grid_normals'"},
      {"raw counts float", replace_with_floats("umbra/raw_counts", {7, 3, 2}), "'umbra/raw_counts'"},
      {"raw counts shape", replace_with_floats("umbra/raw_counts", {7, 6}), "'umbra/raw_counts'"},
      {"layout unknown", [](hid_t f) { H5Ldelete(f, "umbra/geometry/layout", H5P_DEFAULT); }, ""},
      {"scene_info number", replace_with_floats("scene_info", {}), "'scene_info'"},
      {"sensor model not json", replace_with_string("umbra/sensor_model"), "'umbra/sensor_model'"},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(k.name);
    const std::string bad = dir.file("bad.h5");
    fs::copy_file(good, bad, fs::copy_options::overwrite_existing);
    hid_t f = H5Fopen(bad.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    k.damage(f);
    H5Fclose(f);
    auto r = ReadCapture(bad);
    if (std::string(k.name) == "layout unknown") {
      // Without the stored layout tal's rule applies: still a valid confocal capture.
      ASSERT_TRUE(r.ok()) << r.status().ToString();
      EXPECT_EQ(r->geometry.layout, ScanLayout::kConfocalGrid);
      continue;
    }
    ExpectError(r, "bad.h5", k.expect);
  }
}

TEST(CaptureBadInput, ForeignFormatsWithMissingOrWrongFields) {
  TempDir dir;
  // LCT v7.3 with 2-D rect_data, and with a non-numeric class.
  WriteLctV73(dir.file("flat.mat"), {4, 3});
  ExpectError(ReadCapture(dir.file("flat.mat")), "flat.mat", "rect_data");
  WriteLctV73(dir.file("cell.mat"), {4, 3, 2}, "cell");
  ExpectError(ReadCapture(dir.file("cell.mat")), "cell.mat", "rect_data");
  // Phasor field without t0 still reads (t0 = 0); without cameraPos it does not.
  WritePhasorV5(dir.file("no_t0.mat"), 1.0, false);
  auto no_t0 = ReadCapture(dir.file("no_t0.mat"));
  ASSERT_TRUE(no_t0.ok()) << no_t0.status().ToString();
  EXPECT_EQ(no_t0->time.start_s, 0.0);
  {
    mat_t* mat = Mat_CreateVer(dir.file("nocam.mat").c_str(), nullptr, MAT_FT_MAT5);
    const char* fields[] = {"data", "deltat", "laserPos"};
    size_t one[2] = {1, 1}, dd[2] = {2, 3}, ld[2] = {2, 3};
    double data[6] = {1, 2, 3, 4, 5, 6}, deltat = 0.01, laser[6] = {0, 0.1, 0, 0, 0, 0};
    matvar_t* s = Mat_VarCreateStruct("dataset", 2, one, fields, 3);
    Mat_VarSetStructFieldByName(s, "data", 0,
                                Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dd, data, 0));
    Mat_VarSetStructFieldByName(s, "deltat", 0,
                                Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, one, &deltat, 0));
    Mat_VarSetStructFieldByName(s, "laserPos", 0,
                                Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, ld, laser, 0));
    Mat_VarWrite(mat, s, MAT_COMPRESSION_NONE);
    Mat_VarFree(s);
    Mat_Close(mat);
  }
  ExpectError(ReadCapture(dir.file("nocam.mat")), "nocam.mat", "cameraPos");
  // A .mat without any known variable.
  {
    mat_t* mat = Mat_CreateVer(dir.file("other.mat").c_str(), nullptr, MAT_FT_MAT5);
    size_t one[2] = {1, 1};
    double v = 1;
    matvar_t* x = Mat_VarCreate("something", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, one, &v, 0);
    Mat_VarWrite(mat, x, MAT_COMPRESSION_NONE);
    Mat_VarFree(x);
    Mat_Close(mat);
  }
  ExpectError(ReadCapture(dir.file("other.mat")), "other.mat", "not a known capture");
  // Zaragoza without deltaT.
  WriteZaragoza(dir.file("z.hdf5"), false, true);
  hid_t f = H5Fopen(dir.file("z.hdf5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  H5Ldelete(f, "deltaT", H5P_DEFAULT);
  H5Fclose(f);
  ExpectError(ReadCapture(dir.file("z.hdf5")), "z.hdf5", "deltaT");
  // A bin width option for a file that stores its own.
  CaptureReadOptions o;
  o.bin_width_ps = 8;
  WriteZaragoza(dir.file("z2.hdf5"), false, true);
  ExpectError(ReadCapture(dir.file("z2.hdf5"), o), "z2.hdf5", "bin width");
}

TEST(CaptureBadInput, GalvoFolderWithADamagedSibling) {
  UMBRA_REQUIRE_SHARED_DATA("galvo-nonconfocal/data_tuan.mat");
  TempDir dir;
  const std::string src = testing::SharedDataPath("galvo-nonconfocal");
  for (const char* f : {"data_tuan.mat", "laserpoints.mat", "detectpoints.mat", "v_laser.mat", "v_detect.mat",
                        "peak1.mat", "peak2.mat", "transformation.mat"})
    fs::copy_file(src + "/" + f, dir.file(f));
  fs::remove(dir.file("v_detect.mat"));
  ExpectError(ReadCapture(dir.path()), "v_detect.mat", "not found");
  fs::copy_file(dir.file("v_laser.mat"), dir.file("v_detect.mat"));
  CopyTruncated(src + "/peak2.mat", dir.file("peak2.mat.cut"), 0.5);
  fs::rename(dir.file("peak2.mat.cut"), dir.file("peak2.mat"));
  ExpectError(ReadCapture(dir.file("data_tuan.mat")), "peak2.mat", "");
}

TEST(CaptureWrite, InvalidCaptureAndMissingFolderLeaveNothing) {
  TempDir dir;
  Capture c = FullCapture(ScanLayout::kConfocalGrid);
  c.histograms.pop_back();
  Status s = WriteCapture(c, dir.file("c.h5"));
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("c.h5"), std::string::npos);
  EXPECT_TRUE(testing::ListDir(dir.path()).empty());
  EXPECT_FALSE(WriteCapture(FullCapture(ScanLayout::kConfocalGrid), dir.file("no/such/c.h5")).ok());
  EXPECT_TRUE(testing::ListDir(dir.path()).empty());
}

}  // namespace
}  // namespace umbra
