// core/mat_file.h: MATLAB v7.3 and v5 arrays, struct fields, classes and errors.
#include "core/mat_file.h"

#include <gtest/gtest.h>
#include <matio.h>

#include "tests/core/io_test_util.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

using testing::TempDir;

TEST(MatFile, RealV73AndV5Files) {
  UMBRA_REQUIRE_SHARED_DATA("irf/jitter.mat");
  const std::string v73 = testing::SharedDataPath("irf/jitter.mat");
  EXPECT_TRUE(IsMatV73(v73));
  auto counts = ReadMatArray(v73, "counts_1");
  auto t = ReadMatArray(v73, "t_1");
  ASSERT_TRUE(counts.ok() && t.ok()) << counts.status().ToString();
  EXPECT_EQ(counts->numel(), 901u);
  EXPECT_EQ(t->numel(), 901u);
  EXPECT_NEAR(t->values.front(), -83.872e-12, 1e-15);
  EXPECT_NEAR(t->values[1] - t->values[0], 0.8145e-12, 0.001e-12);
  auto names = ListMatVariables(v73);
  ASSERT_TRUE(names.ok());
  EXPECT_EQ(names->size(), 2u);
  testing::ExpectOneLineNaming(ReadMatArray(v73, "nothing").status(), "jitter.mat", "'nothing'");
  UMBRA_REQUIRE_SHARED_DATA("irf/jitter_info.mat");
  const std::string v5 = testing::SharedDataPath("irf/jitter_info.mat");
  EXPECT_FALSE(IsMatV73(v5));
  auto w = ReadMatArray(v5, "jitter_weight");
  ASSERT_TRUE(w.ok());
  EXPECT_EQ(w->dims, (std::vector<size_t>{40, 1}));
}

TEST(MatFile, V5StructFieldsClassesAndErrors) {
  TempDir dir;
  const std::string path = dir.file("s.mat");
  {
    mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
    std::int32_t ints[6] = {1, -2, 3, -4, 5, 2000000000};
    size_t d23[2] = {2, 3}, one[2] = {1, 1};
    matvar_t* a = Mat_VarCreate("ints", MAT_C_INT32, MAT_T_INT32, 2, d23, ints, 0);
    Mat_VarWrite(mat, a, MAT_COMPRESSION_ZLIB);
    Mat_VarFree(a);
    const char* fields[] = {"x"};
    matvar_t* s = Mat_VarCreateStruct("st", 2, one, fields, 1);
    double x = 4.5;
    Mat_VarSetStructFieldByName(s, "x", 0, Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, one, &x, 0));
    Mat_VarWrite(mat, s, MAT_COMPRESSION_NONE);
    Mat_VarFree(s);
    char text[] = "hello";
    size_t td[2] = {1, 5};
    matvar_t* c = Mat_VarCreate("text", MAT_C_CHAR, MAT_T_UINT8, 2, td, text, 0);
    Mat_VarWrite(mat, c, MAT_COMPRESSION_NONE);
    Mat_VarFree(c);
    Mat_Close(mat);
  }
  auto ints = ReadMatArray(path, "ints");
  ASSERT_TRUE(ints.ok()) << ints.status().ToString();
  EXPECT_EQ(ints->class_name, "int32");
  EXPECT_EQ(ints->at(1, 2), 2000000000.0);
  EXPECT_EQ(ints->at(1, 0), -2.0);
  auto x = ReadMatArray(path, "st.x");
  ASSERT_TRUE(x.ok());
  EXPECT_EQ(x->values[0], 4.5);
  testing::ExpectOneLineNaming(ReadMatArray(path, "st.y").status(), "s.mat", "no field 'y'");
  testing::ExpectOneLineNaming(ReadMatArray(path, "ints.y").status(), "s.mat", "expected a struct");
  testing::ExpectOneLineNaming(ReadMatArray(path, "text").status(), "s.mat", "char");
  testing::ExpectOneLineNaming(ReadMatArray(path, "missing").status(), "s.mat", "'missing' is missing");
  testing::WriteTextFile(dir.file("e.mat"), "");
  testing::ExpectOneLineNaming(ReadMatArray(dir.file("e.mat"), "x").status(), "e.mat", "empty");
  testing::WriteTextFile(dir.file("junk.mat"), std::string(300, 'j'));
  testing::ExpectOneLineNaming(ReadMatArray(dir.file("junk.mat"), "x").status(), "junk.mat");
  testing::Truncate(path, dir.file("cut.mat"), 0.6);
  testing::ExpectOneLineNaming(ReadMatArray(dir.file("cut.mat"), "text").status(), "cut.mat");
}

}  // namespace
}  // namespace umbra
