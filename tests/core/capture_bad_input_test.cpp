// Bad input to the capture readers and writer, of every kind: one clear error naming the file, nothing
// written.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <matio.h>

#include <filesystem>
#include <fstream>

#include "core/capture_io.h"
#include "core/mat_file.h"
#include "tests/core/capture_test_files.h"
#include "tests/support/native_file_edit.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

namespace fs = std::filesystem;
using testing::EditUmbraJson;
using testing::FullCapture;
using testing::ReplaceRootAttribute;
using testing::TempDir;
using testing::WriteLctV73;
using testing::WritePhasorV5;
using testing::WriteZaragoza;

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
      {"raw counts float",
       [](hid_t f) {
         ReplaceRootAttribute<double>(f, "umbra_raw_counts", {7, 3, 2}, std::vector<double>(42, 1.0),
                                      H5T_NATIVE_DOUBLE);
       },
       "'umbra_raw_counts'"},
      {"raw counts shape",
       [](hid_t f) {
         ReplaceRootAttribute<std::uint32_t>(f, "umbra_raw_counts", {7, 6}, std::vector<std::uint32_t>(42, 1),
                                             H5T_NATIVE_UINT32);
       },
       "'umbra_raw_counts'"},
      {"acquisition order float",
       [](hid_t f) {
         ReplaceRootAttribute<double>(f, "umbra_acquisition_order", {6}, std::vector<double>(6, 0.5),
                                      H5T_NATIVE_DOUBLE);
       },
       "'umbra_acquisition_order'"},
      {"layout unknown",
       [](hid_t f) { EditUmbraJson(f, [](nlohmann::json& j) { j["geometry"].erase("layout"); }); }, ""},
      {"scene_info number", replace_with_floats("scene_info", {}), "'scene_info'"},
      {"sensor model not an object",
       [](hid_t f) { EditUmbraJson(f, [](nlohmann::json& j) { j["sensor_model"] = "abc"; }); },
       "sensor_model"},
      {"umbra not json", [](hid_t f) { EditUmbraJson(f, nullptr, "{abc"); }, "'umbra'"},
      {"newer format", [](hid_t f) { EditUmbraJson(f, [](nlohmann::json& j) { j["format_version"] = 3; }); },
       "format_version 3"},
      {"grid not two integers",
       [](hid_t f) { EditUmbraJson(f, [](nlohmann::json& j) {
                       j["geometry"]["laser_grid"] = {3, 2.5};
                     }); },
       "geometry.laser_grid"},
      {"auxiliary missing", [](hid_t f) { H5Adelete(f, "umbra_auxiliary:voltages"); },
       "'umbra_auxiliary:voltages'"},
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
