#include "tests/core/capture_test_files.h"

#include <gtest/gtest.h>
#include <matio.h>

#include <cmath>
#include <cstring>

#include "core/internal/hdf5_file.h"
#include "core/mat_file.h"
#include "core/units.h"
#include "tests/support/test_support.h"

namespace umbra::testing {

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

// dataset.data [N][T] (MATLAB), laserPos [N][3], cameraPos [1][3], deltat, t0, t = T.
void WritePhasorV5(const std::string& path, double unit_scale, bool include_t0) {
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

void WriteLctV73(const std::string& path, const std::vector<hsize_t>& matlab_dims, const char* cls) {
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

}  // namespace umbra::testing
