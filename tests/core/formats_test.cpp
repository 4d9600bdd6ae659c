// PLY/OBJ, PNG, EXR, volume.h5, JSON and .mat arrays: round trips and bad input.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <matio.h>
#include <png.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/exr_io.h"
#include "core/hdf5_file.h"
#include "core/json_io.h"
#include "core/mat_file.h"
#include "core/mesh_io.h"
#include "core/png_io.h"
#include "core/volume_io.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

void ExpectOneLineNaming(const Status& s, const std::string& file, const std::string& words = "") {
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(file), std::string::npos) << s.message();
  EXPECT_NE(s.message().find(words), std::string::npos) << s.message();
  EXPECT_EQ(s.message().find('\n'), std::string::npos) << s.message();
}

void Truncate(const std::string& from, const std::string& to, double fraction) {
  std::ifstream in(from, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(to, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size() * fraction));
}

Mesh TestMesh() {
  Mesh m;
  m.vertices = {{0, 0, 1}, {1, 0, 1.5}, {0, 1, 1.25}, {1, 1, 0.1 + 1e-13}};
  m.faces = {{0, 1, 2}, {1, 3, 2}};
  m.vertex_albedo = {0.5, 0.25, 1.0, 1.0 / 3.0};
  return m;
}

// ---- Mesh
// ----------------------------------------------------------------------------------------------------

TEST(MeshIo, PlyBinaryAndAsciiRoundTripsExactly) {
  TempDir dir;
  Mesh m = TestMesh();
  for (bool binary : {true, false}) {
    const std::string path = dir.file(binary ? "b.ply" : "a.ply");
    ASSERT_TRUE(WritePly(m, path, binary).ok());
    auto back = ReadMesh(path);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_EQ(back->vertices, m.vertices);
    EXPECT_EQ(back->faces, m.faces);
    EXPECT_EQ(back->vertex_albedo, m.vertex_albedo);
  }
  m.vertex_albedo.clear();
  m.face_albedo = {0.2, 0.7};
  ASSERT_TRUE(WritePly(m, dir.file("f.ply")).ok());
  auto back = ReadMesh(dir.file("f.ply"));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->face_albedo, m.face_albedo);
  EXPECT_TRUE(back->vertex_albedo.empty());
}

TEST(MeshIo, BigEndianPlyWithColoursAndQuads) {
  TempDir dir;
  std::string data =
      "ply\nformat binary_big_endian 1.0\ncomment made by hand\nelement vertex 4\nproperty float x\n"
      "property float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
      "element face 1\nproperty list uchar uint vertex_indices\nelement extra 1\nproperty int "
      "thing\nend_header\n";
  auto put_be = [&](const auto& v) {
    char b[sizeof(v)];
    std::memcpy(b, &v, sizeof(v));
    if constexpr (std::endian::native == std::endian::little) std::reverse(b, b + sizeof(v));
    data.append(b, sizeof(v));
  };
  const float xyz[4][3] = {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  for (const auto& p : xyz) {
    for (float v : p) put_be(v);
    for (std::uint8_t c : {std::uint8_t{255}, std::uint8_t{0}, std::uint8_t{0}})
      data.push_back(static_cast<char>(c));
  }
  data.push_back(4);
  for (std::uint32_t i : {0u, 1u, 2u, 3u}) put_be(i);
  put_be(std::int32_t{7});
  testing::WriteTextFile(dir.file("be.ply"), data);
  auto m = ReadMesh(dir.file("be.ply"));
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->num_vertices(), 4);
  EXPECT_EQ(m->num_faces(), 2);  // quad fanned into two triangles
  EXPECT_DOUBLE_EQ(m->vertices[2].y(), 1.0);
  ASSERT_EQ(m->vertex_albedo.size(), 4u);
  EXPECT_NEAR(m->vertex_albedo[0], 1.0 / 3.0, 1e-12);
}

TEST(MeshIo, ObjWithQuadsNegativeIndicesAndColours) {
  TempDir dir;
  testing::WriteTextFile(
      dir.file("m.obj"),
      "# test\no thing\nv 0 0 1 0.5 0.5 0.5\nv 1 0 1 0.5 0.5 0.5\nv 1 1 1 1 1 1\nv 0 1 1 0 0 0\n"
      "vn 0 0 1\nf 1/1/1 2/2/1 3/3/1 4/4/1\nf -4 -3 -2\n");
  auto m = ReadMesh(dir.file("m.obj"));
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->num_faces(), 3);
  EXPECT_EQ(m->faces[2], Eigen::Vector3i(0, 1, 2));
  EXPECT_DOUBLE_EQ(m->vertex_albedo[2], 1.0);
}

TEST(MeshIo, BadInput) {
  TempDir dir;
  ExpectOneLineNaming(ReadMesh(dir.file("none.ply")).status(), "none.ply", "not found");
  testing::WriteTextFile(dir.file("empty.ply"), "");
  ExpectOneLineNaming(ReadMesh(dir.file("empty.ply")).status(), "empty.ply", "empty");
  testing::WriteTextFile(dir.file("x.stl"), "solid x\n");
  ExpectOneLineNaming(ReadMesh(dir.file("x.stl")).status(), "x.stl", "unknown mesh format");
  testing::WriteTextFile(dir.file("nomagic.ply"), "hello\n");
  ExpectOneLineNaming(ReadMesh(dir.file("nomagic.ply")).status(), "nomagic.ply", "magic");
  testing::WriteTextFile(dir.file("noend.ply"), "ply\nformat ascii 1.0\nelement vertex 1\n");
  ExpectOneLineNaming(ReadMesh(dir.file("noend.ply")).status(), "noend.ply", "end_header");
  testing::WriteTextFile(dir.file("short.ply"),
                         "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                         "property float z\nend_header\n0 0 0\n1 1 1\n");
  ExpectOneLineNaming(ReadMesh(dir.file("short.ply")).status(), "short.ply", "truncated");
  testing::WriteTextFile(dir.file("word.ply"),
                         "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                         "property float z\nend_header\n0 zero 0\n");
  ExpectOneLineNaming(ReadMesh(dir.file("word.ply")).status(), "word.ply", "not a number");
  testing::WriteTextFile(
      dir.file("index.ply"),
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  ExpectOneLineNaming(ReadMesh(dir.file("index.ply")).status(), "index.ply", "vertex 7");
  testing::WriteTextFile(dir.file("nox.ply"),
                         "ply\nformat ascii 1.0\nelement vertex 1\nproperty float y\nend_header\n1\n");
  ExpectOneLineNaming(ReadMesh(dir.file("nox.ply")).status(), "nox.ply", "x, y or z");
  testing::WriteTextFile(dir.file("huge.ply"),
                         "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
                         "property float y\nproperty float z\nend_header\n");
  ExpectOneLineNaming(ReadMesh(dir.file("huge.ply")).status(), "huge.ply", "too short");
  ASSERT_TRUE(WritePly(TestMesh(), dir.file("good.ply")).ok());
  Truncate(dir.file("good.ply"), dir.file("cut.ply"), 0.8);
  ExpectOneLineNaming(ReadMesh(dir.file("cut.ply")).status(), "cut.ply", "truncated");
  testing::WriteTextFile(dir.file("bad.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 9\n");
  ExpectOneLineNaming(ReadMesh(dir.file("bad.obj")).status(), "bad.obj", "line 3");
  testing::WriteTextFile(dir.file("empty.obj"), "# nothing\n");
  ExpectOneLineNaming(ReadMesh(dir.file("empty.obj")).status(), "empty.obj", "no vertices");
  // Writing an invalid mesh leaves no file.
  Mesh bad = TestMesh();
  bad.faces.push_back({0, 1, 9});
  EXPECT_FALSE(WritePly(bad, dir.file("out.ply")).ok());
  EXPECT_FALSE(fs::exists(dir.file("out.ply")));
}

// ---- PNG
// -----------------------------------------------------------------------------------------------------

struct Png {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};
Png ReadPngForTest(const std::string& path) {
  png_image image;
  std::memset(&image, 0, sizeof(image));
  image.version = PNG_IMAGE_VERSION;
  Png out;
  if (!png_image_begin_read_from_file(&image, path.c_str())) return out;
  image.format = PNG_FORMAT_RGB;
  out.rgb.resize(PNG_IMAGE_SIZE(image));
  png_image_finish_read(&image, nullptr, out.rgb.data(), 0, nullptr);
  out.width = static_cast<int>(image.width);
  out.height = static_cast<int>(image.height);
  return out;
}

TEST(PngIo, ColourMapsNanAndColourBar) {
  TempDir dir;
  Image img = Image::Zeros(4, 2);
  img.at(0, 0) = 0.0f;
  img.at(1, 0) = 1.0f;
  img.at(2, 0) = NAN;
  img.at(3, 0) = 5.0f;  // clamped to the top
  ASSERT_TRUE(WritePng(dir.file("g.png"), img, Colormap::kGray, 0.0, 1.0).ok());
  Png g = ReadPngForTest(dir.file("g.png"));
  ASSERT_EQ(g.width, 4);
  ASSERT_EQ(g.height, 2);
  EXPECT_EQ(g.rgb[0], 0);
  EXPECT_EQ(g.rgb[3], 255);
  EXPECT_EQ(g.rgb[9], 255);
  EXPECT_EQ(g.rgb[6], 112);  // NaN: neutral blue-grey
  EXPECT_EQ(g.rgb[8], 128);
  ASSERT_TRUE(WritePng(dir.file("v.png"), img, Colormap::kViridis, 0.0, 1.0, true).ok());
  Png v = ReadPngForTest(dir.file("v.png"));
  EXPECT_GT(v.width, 4);  // colour bar added
  // viridis: dark purple at 0, yellow at 1.
  EXPECT_NEAR(v.rgb[0], 68, 3);
  EXPECT_NEAR(v.rgb[2], 84, 3);
  EXPECT_NEAR(v.rgb[3], 253, 3);
  EXPECT_NEAR(v.rgb[4], 231, 3);
  for (Colormap map : {Colormap::kInferno, Colormap::kCoolWarm})
    EXPECT_TRUE(WritePng(dir.file("m.png"), img, map, -1.0, 1.0).ok());
}

TEST(PngIo, BadInputWritesNothing) {
  TempDir dir;
  Image img = Image::Zeros(3, 3);
  img.pixels.pop_back();
  ExpectOneLineNaming(WritePng(dir.file("a.png"), img, Colormap::kGray, 0, 1), "a.png");
  ExpectOneLineNaming(WritePng(dir.file("b.png"), Image::Zeros(2, 2), Colormap::kGray, 0, NAN), "b.png");
  ExpectOneLineNaming(WritePngRgb(dir.file("c.png"), 2, 2, std::vector<std::uint8_t>(5)), "c.png");
  EXPECT_TRUE(testing::ListDir(dir.path()).empty());
  EXPECT_FALSE(WritePngRgb(dir.file("missing/d.png"), 1, 1, {1, 2, 3}).ok());
}

// ---- EXR
// -----------------------------------------------------------------------------------------------------

TEST(ExrIo, RoundTripKeepsNan) {
  TempDir dir;
  Image img = Image::Zeros(5, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) img.at(x, y) = 0.1f * x + 1.7f * y;
  img.at(2, 1) = NAN;
  ASSERT_TRUE(WriteExr(dir.file("d.exr"), img).ok());
  auto back = ReadExr(dir.file("d.exr"));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->width, 5);
  ASSERT_EQ(back->height, 3);
  for (size_t i = 0; i < img.pixels.size(); ++i) {
    if (std::isnan(img.pixels[i]))
      EXPECT_TRUE(std::isnan(back->pixels[i]));
    else
      EXPECT_EQ(back->pixels[i], img.pixels[i]);
  }
}

void WriteExrChannel(const std::string& path, const char* channel) {
  std::vector<float> v(4, 2.5f);
  Imf::Header header(2, 2);
  header.channels().insert(channel, Imf::Channel(Imf::FLOAT));
  Imf::OutputFile file(path.c_str(), header);
  Imf::FrameBuffer fb;
  fb.insert(channel,
            Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(v.data()), sizeof(float), 2 * sizeof(float)));
  file.setFrameBuffer(fb);
  file.writePixels(2);
}

TEST(ExrIo, ReadsYAndRejectsOthers) {
  TempDir dir;
  WriteExrChannel(dir.file("y.exr"), "Y");
  auto y = ReadExr(dir.file("y.exr"));
  ASSERT_TRUE(y.ok()) << y.status().ToString();
  EXPECT_EQ(y->at(1, 1), 2.5f);
  WriteExrChannel(dir.file("r.exr"), "R");
  ExpectOneLineNaming(ReadExr(dir.file("r.exr")).status(), "r.exr", "'Z' or 'Y'");
  testing::WriteTextFile(dir.file("e.exr"), "");
  ExpectOneLineNaming(ReadExr(dir.file("e.exr")).status(), "e.exr", "empty");
  testing::WriteTextFile(dir.file("t.exr"), "not an exr file at all");
  ExpectOneLineNaming(ReadExr(dir.file("t.exr")).status(), "t.exr", "EXR");
  Image big = Image::Zeros(64, 64);
  ASSERT_TRUE(WriteExr(dir.file("big.exr"), big).ok());
  Truncate(dir.file("big.exr"), dir.file("cut.exr"), 0.5);
  ExpectOneLineNaming(ReadExr(dir.file("cut.exr")).status(), "cut.exr");
  EXPECT_FALSE(WriteExr(dir.file("x.exr"), Image{}).ok());
  EXPECT_FALSE(fs::exists(dir.file("x.exr")));
}

// ---- Volume
// --------------------------------------------------------------------------------------------------

TEST(VolumeIo, RoundTripAndLayout) {
  TempDir dir;
  Volume v = Volume::Zeros({-0.5, 0.5, -0.25, 0.25, 0.1, 1.1}, 4, 3, 5);
  for (size_t i = 0; i < v.values.size(); ++i) v.values[i] = 0.01f * i;
  ASSERT_TRUE(WriteVolume(v, dir.file("volume.h5")).ok());
  auto back = ReadVolume(dir.file("volume.h5"));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->values, v.values);
  EXPECT_EQ(back->x, v.x);
  EXPECT_EQ(back->z, v.z);
  EXPECT_TRUE(IsVolumeFile(dir.file("volume.h5")));
  // (X, Y, Z) on disk with z fastest.
  auto f = h5::File::OpenReadOnly(dir.file("volume.h5"));
  std::vector<hsize_t> shape;
  auto raw = f->Read<float>("volume", &shape);
  ASSERT_TRUE(raw.ok());
  EXPECT_EQ(shape, (std::vector<hsize_t>{4, 3, 5}));
  EXPECT_EQ((*raw)[(2 * 3 + 1) * 5 + 4], v.at(2, 1, 4));
}

TEST(VolumeIo, BadInput) {
  TempDir dir;
  Volume v = Volume::Zeros({-0.5, 0.5, -0.25, 0.25, 0.1, 1.1}, 4, 3, 5);
  ASSERT_TRUE(WriteVolume(v, dir.file("good.h5")).ok());
  {
    auto f = h5::File::Create(dir.file("rank.h5"));
    ASSERT_TRUE(f->Write("volume", {4, 15}, v.values).ok());
  }
  ExpectOneLineNaming(ReadVolume(dir.file("rank.h5")).status(), "rank.h5", "rank 3");
  {
    auto f = h5::File::Create(dir.file("str.h5"));
    ASSERT_TRUE(f->WriteString("volume", "no").ok());
  }
  ExpectOneLineNaming(ReadVolume(dir.file("str.h5")).status(), "str.h5", "'volume'");
  {
    auto f = h5::File::Create(dir.file("nox.h5"));
    ASSERT_TRUE(f->Write("volume", {4, 3, 5}, v.values).ok());
    ASSERT_TRUE(f->Write("x", {3}, std::vector<double>{1, 2, 3}).ok());
  }
  ExpectOneLineNaming(ReadVolume(dir.file("nox.h5")).status(), "nox.h5", "'x'");
  ExpectOneLineNaming(ReadVolume(dir.file("missing.h5")).status(), "missing.h5", "not found");
  testing::WriteTextFile(dir.file("empty.h5"), "");
  ExpectOneLineNaming(ReadVolume(dir.file("empty.h5")).status(), "empty.h5", "empty");
  Truncate(dir.file("good.h5"), dir.file("cut.h5"), 0.5);
  ExpectOneLineNaming(ReadVolume(dir.file("cut.h5")).status(), "cut.h5");
  Volume bad = v;
  bad.values.pop_back();
  EXPECT_FALSE(WriteVolume(bad, dir.file("out.h5")).ok());
  EXPECT_FALSE(fs::exists(dir.file("out.h5")));
}

// ---- JSON
// ----------------------------------------------------------------------------------------------------

TEST(JsonIo, RoundTripAndBadInput) {
  TempDir dir;
  const nlohmann::json j = {{"mode", "confocal"}, {"grid", {32, 32}}, {"wall_size_m", 1.5}};
  ASSERT_TRUE(WriteJsonFile(dir.file("p.json"), j).ok());
  auto back = ReadJsonFile(dir.file("p.json"));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, j);
  testing::WriteTextFile(dir.file("bad.json"), "{\"mode\": ");
  ExpectOneLineNaming(ReadJsonFile(dir.file("bad.json")).status(), "bad.json", "not valid JSON");
  testing::WriteTextFile(dir.file("empty.json"), " \n");
  ExpectOneLineNaming(ReadJsonFile(dir.file("empty.json")).status(), "empty.json", "empty");
  ExpectOneLineNaming(ReadJsonFile(dir.file("none.json")).status(), "none.json", "not found");
}

// ---- MATLAB arrays
// -------------------------------------------------------------------------------------------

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
  ExpectOneLineNaming(ReadMatArray(v73, "nothing").status(), "jitter.mat", "'nothing'");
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
  ExpectOneLineNaming(ReadMatArray(path, "st.y").status(), "s.mat", "no field 'y'");
  ExpectOneLineNaming(ReadMatArray(path, "ints.y").status(), "s.mat", "expected a struct");
  ExpectOneLineNaming(ReadMatArray(path, "text").status(), "s.mat", "char");
  ExpectOneLineNaming(ReadMatArray(path, "missing").status(), "s.mat", "'missing' is missing");
  testing::WriteTextFile(dir.file("e.mat"), "");
  ExpectOneLineNaming(ReadMatArray(dir.file("e.mat"), "x").status(), "e.mat", "empty");
  testing::WriteTextFile(dir.file("junk.mat"), std::string(300, 'j'));
  ExpectOneLineNaming(ReadMatArray(dir.file("junk.mat"), "x").status(), "junk.mat");
  Truncate(path, dir.file("cut.mat"), 0.6);
  ExpectOneLineNaming(ReadMatArray(dir.file("cut.mat"), "text").status(), "cut.mat");
}

TEST(Hdf5File, ErrorsNameFileAndDatasetWithoutHdf5Noise) {
  TempDir dir;
  {
    auto f = h5::File::Create(dir.file("a.h5"));
    ASSERT_TRUE(f->WriteScalar("g/x", 2.0).ok());
    ASSERT_TRUE(f->WriteBool("flag", true).ok());
    ASSERT_TRUE(f->WriteEnum("e", {{"A", 1}, {"B", 7}}, 7).ok());
  }
  auto f = h5::File::OpenReadOnly(dir.file("a.h5"));
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(*f->ReadScalar("g/x"), 2.0);
  EXPECT_EQ(*f->ReadScalar("flag"), 1.0);
  EXPECT_EQ(*f->ReadScalar("e"), 7.0);
  EXPECT_TRUE(f->IsGroup("g"));
  ExpectOneLineNaming(f->ReadScalar("g").status(), "a.h5", "'g'");
  ExpectOneLineNaming(f->ReadScalar("g/y").status(), "a.h5", "'g/y'");
  ExpectOneLineNaming(f->ReadString("g/x").status(), "a.h5", "expected a string");
  // HDF5's own error stack stays silent: nothing reaches stderr.
  ::testing::internal::CaptureStderr();
  auto missing = h5::File::OpenReadOnly(dir.file("a.h5"))->Read<double>("nope/deeper");
  testing::WriteTextFile(dir.file("junk.h5"), "\x89HDF\r\n\x1a\n garbage garbage garbage");
  auto junk = h5::File::OpenReadOnly(dir.file("junk.h5"));
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_FALSE(missing.ok());
  ExpectOneLineNaming(junk.status(), "junk.h5");
}

}  // namespace
}  // namespace umbra
