// core/mesh_io.h: PLY (binary, ASCII, big-endian, colours, quads) and OBJ round trips and bad input.
#include "core/mesh_io.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "tests/core/io_test_util.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

Mesh TestMesh() {
  Mesh m;
  m.vertices = {{0, 0, 1}, {1, 0, 1.5}, {0, 1, 1.25}, {1, 1, 0.1 + 1e-13}};
  m.faces = {{0, 1, 2}, {1, 3, 2}};
  m.vertex_albedo = {0.5, 0.25, 1.0, 1.0 / 3.0};
  return m;
}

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
  testing::ExpectOneLineNaming(ReadMesh(dir.file("none.ply")).status(), "none.ply", "not found");
  testing::WriteTextFile(dir.file("empty.ply"), "");
  testing::ExpectOneLineNaming(ReadMesh(dir.file("empty.ply")).status(), "empty.ply", "empty");
  testing::WriteTextFile(dir.file("x.stl"), "solid x\n");
  testing::ExpectOneLineNaming(ReadMesh(dir.file("x.stl")).status(), "x.stl", "unknown mesh format");
  testing::WriteTextFile(dir.file("nomagic.ply"), "hello\n");
  testing::ExpectOneLineNaming(ReadMesh(dir.file("nomagic.ply")).status(), "nomagic.ply", "magic");
  testing::WriteTextFile(dir.file("noend.ply"), "ply\nformat ascii 1.0\nelement vertex 1\n");
  testing::ExpectOneLineNaming(ReadMesh(dir.file("noend.ply")).status(), "noend.ply", "end_header");
  testing::WriteTextFile(dir.file("short.ply"),
                         "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                         "property float z\nend_header\n0 0 0\n1 1 1\n");
  testing::ExpectOneLineNaming(ReadMesh(dir.file("short.ply")).status(), "short.ply", "truncated");
  testing::WriteTextFile(dir.file("word.ply"),
                         "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                         "property float z\nend_header\n0 zero 0\n");
  testing::ExpectOneLineNaming(ReadMesh(dir.file("word.ply")).status(), "word.ply", "not a number");
  testing::WriteTextFile(
      dir.file("index.ply"),
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  testing::ExpectOneLineNaming(ReadMesh(dir.file("index.ply")).status(), "index.ply", "vertex 7");
  testing::WriteTextFile(dir.file("nox.ply"),
                         "ply\nformat ascii 1.0\nelement vertex 1\nproperty float y\nend_header\n1\n");
  testing::ExpectOneLineNaming(ReadMesh(dir.file("nox.ply")).status(), "nox.ply", "x, y or z");
  testing::WriteTextFile(dir.file("huge.ply"),
                         "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
                         "property float y\nproperty float z\nend_header\n");
  testing::ExpectOneLineNaming(ReadMesh(dir.file("huge.ply")).status(), "huge.ply", "too short");
  ASSERT_TRUE(WritePly(TestMesh(), dir.file("good.ply")).ok());
  testing::Truncate(dir.file("good.ply"), dir.file("cut.ply"), 0.8);
  testing::ExpectOneLineNaming(ReadMesh(dir.file("cut.ply")).status(), "cut.ply", "truncated");
  testing::WriteTextFile(dir.file("bad.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 9\n");
  testing::ExpectOneLineNaming(ReadMesh(dir.file("bad.obj")).status(), "bad.obj", "line 3");
  testing::WriteTextFile(dir.file("empty.obj"), "# nothing\n");
  testing::ExpectOneLineNaming(ReadMesh(dir.file("empty.obj")).status(), "empty.obj", "no vertices");
  // Writing an invalid mesh leaves no file.
  Mesh bad = TestMesh();
  bad.faces.push_back({0, 1, 9});
  EXPECT_FALSE(WritePly(bad, dir.file("out.ply")).ok());
  EXPECT_FALSE(fs::exists(dir.file("out.ply")));
}

}  // namespace
}  // namespace umbra
