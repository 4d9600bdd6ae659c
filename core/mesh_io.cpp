#include "core/mesh_io.h"
#include "core/file_paths.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/atomic_file.h"

namespace umbra {

namespace {

// ---- PLY -------------------------------------------------------------------------------------------------

enum class PlyType { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };

bool ParsePlyType(const std::string& s, PlyType* t) {
  static const std::pair<const char*, PlyType> kNames[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUInt8},
      {"uint8", PlyType::kUInt8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUInt16},  {"uint16", PlyType::kUInt16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUInt32},     {"uint32", PlyType::kUInt32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& [name, type] : kNames)
    if (s == name) {
      *t = type;
      return true;
    }
  return false;
}

size_t PlyTypeSize(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUInt8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUInt16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUInt32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 1;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool is_list = false;
  PlyType count_type = PlyType::kUInt8;
};

struct PlyElement {
  std::string name;
  size_t count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { kAscii, kBinaryLittle, kBinaryBig };

// Reads values one after another from the body of a PLY file, ascii or binary.
class PlyReader {
 public:
  PlyReader(const std::string& path, const std::string& data, size_t offset, PlyFormat format)
      : path_(path), data_(data), pos_(offset), format_(format) {}

  Status Read(PlyType type, double* out) {
    if (format_ == PlyFormat::kAscii) return ReadAscii(out);
    const size_t n = PlyTypeSize(type);
    if (pos_ + n > data_.size()) return FormatError(path_ + ": file is truncated (binary data ends early)");
    unsigned char b[8];
    std::memcpy(b, data_.data() + pos_, n);
    pos_ += n;
    const bool swap = (format_ == PlyFormat::kBinaryBig) == (std::endian::native == std::endian::little);
    if (swap) std::reverse(b, b + n);
    switch (type) {
      case PlyType::kInt8:
        *out = static_cast<std::int8_t>(b[0]);
        break;
      case PlyType::kUInt8:
        *out = b[0];
        break;
      case PlyType::kInt16:
        *out = Load<std::int16_t>(b);
        break;
      case PlyType::kUInt16:
        *out = Load<std::uint16_t>(b);
        break;
      case PlyType::kInt32:
        *out = Load<std::int32_t>(b);
        break;
      case PlyType::kUInt32:
        *out = Load<std::uint32_t>(b);
        break;
      case PlyType::kFloat32:
        *out = Load<float>(b);
        break;
      case PlyType::kFloat64:
        *out = Load<double>(b);
        break;
    }
    return Status::Ok();
  }
  size_t remaining() const { return data_.size() - pos_; }

 private:
  template <typename T>
  static T Load(const unsigned char* b) {
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
  }
  Status ReadAscii(double* out) {
    while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    if (pos_ >= data_.size())
      return FormatError(path_ + ": file is truncated (fewer values than the header declares)");
    const size_t start = pos_;
    while (pos_ < data_.size() && !std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    const std::string token = data_.substr(start, pos_ - start);
    char* end = nullptr;
    *out = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0')
      return FormatError(fmt::format("{}: '{}' is not a number", path_, token));
    return Status::Ok();
  }

  const std::string& path_;
  const std::string& data_;
  size_t pos_;
  PlyFormat format_;
};

Result<Mesh> ReadPly(const std::string& path, const std::string& data) {
  // Header.
  const size_t header_end = data.find("end_header");
  if (header_end == std::string::npos) return FormatError(path + ": PLY header has no 'end_header'");
  size_t body = data.find('\n', header_end);
  if (body == std::string::npos) return FormatError(path + ": file is truncated after the PLY header");
  ++body;
  std::istringstream header(data.substr(0, header_end));
  std::string line;
  std::getline(header, line);  // "ply"
  PlyFormat format = PlyFormat::kAscii;
  bool have_format = false;
  std::vector<PlyElement> elements;
  while (std::getline(header, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string keyword;
    ls >> keyword;
    if (keyword.empty() || keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "format") {
      std::string f;
      ls >> f;
      if (f == "ascii")
        format = PlyFormat::kAscii;
      else if (f == "binary_little_endian")
        format = PlyFormat::kBinaryLittle;
      else if (f == "binary_big_endian")
        format = PlyFormat::kBinaryBig;
      else
        return FormatError(fmt::format("{}: unknown PLY format '{}'", path, f));
      have_format = true;
    } else if (keyword == "element") {
      PlyElement e;
      long long count = -1;
      ls >> e.name >> count;
      if (e.name.empty() || count < 0)
        return FormatError(fmt::format("{}: bad PLY element line '{}'", path, line));
      e.count = static_cast<size_t>(count);
      elements.push_back(e);
    } else if (keyword == "property") {
      if (elements.empty()) return FormatError(path + ": PLY property before any element");
      PlyProperty p;
      std::string type;
      ls >> type;
      if (type == "list") {
        std::string ct, it;
        ls >> ct >> it >> p.name;
        p.is_list = true;
        if (!ParsePlyType(ct, &p.count_type) || !ParsePlyType(it, &p.type))
          return FormatError(fmt::format("{}: bad PLY list property '{}'", path, line));
      } else {
        ls >> p.name;
        if (!ParsePlyType(type, &p.type))
          return FormatError(fmt::format("{}: unknown PLY type '{}'", path, type));
      }
      if (p.name.empty())
        return FormatError(fmt::format("{}: PLY property without a name: '{}'", path, line));
      elements.back().properties.push_back(p);
    } else {
      return FormatError(fmt::format("{}: unknown PLY header line '{}'", path, line));
    }
  }
  if (!have_format) return FormatError(path + ": PLY header has no 'format' line");

  Mesh mesh;
  PlyReader reader(path, data, body, format);
  bool have_vertices = false;
  for (const PlyElement& e : elements) {
    // Every element needs at least one byte (binary) or one character per value: reject absurd counts early.
    if (e.count > reader.remaining() + 1)
      return FormatError(fmt::format("{}: element '{}' declares {} entries but the file is too short", path,
                                     e.name, e.count));
    if (e.name == "vertex") {
      have_vertices = true;
      int ix = -1, iy = -1, iz = -1, ialb = -1, ir = -1, ig = -1, ib = -1;
      for (size_t k = 0; k < e.properties.size(); ++k) {
        const std::string& n = e.properties[k].name;
        const int ik = static_cast<int>(k);
        if (n == "x")
          ix = ik;
        else if (n == "y")
          iy = ik;
        else if (n == "z")
          iz = ik;
        else if (n == "albedo")
          ialb = ik;
        else if (n == "red" || n == "r")
          ir = ik;
        else if (n == "green" || n == "g")
          ig = ik;
        else if (n == "blue" || n == "b")
          ib = ik;
      }
      if (ix < 0 || iy < 0 || iz < 0) return FormatError(path + ": PLY vertex element lacks x, y or z");
      const bool rgb = ialb < 0 && ir >= 0 && ig >= 0 && ib >= 0;
      const bool rgb_bytes = rgb && e.properties[ir].type == PlyType::kUInt8;
      mesh.vertices.resize(e.count);
      if (ialb >= 0 || rgb) mesh.vertex_albedo.resize(e.count);
      std::vector<double> values(e.properties.size());
      for (size_t v = 0; v < e.count; ++v) {
        for (size_t k = 0; k < e.properties.size(); ++k) {
          const PlyProperty& p = e.properties[k];
          if (p.is_list) {
            double n = 0;
            UMBRA_RETURN_IF_ERROR(reader.Read(p.count_type, &n));
            for (int i = 0; i < static_cast<int>(n); ++i)
              UMBRA_RETURN_IF_ERROR(reader.Read(p.type, &values[k]));
          } else {
            UMBRA_RETURN_IF_ERROR(reader.Read(p.type, &values[k]));
          }
        }
        mesh.vertices[v] = Eigen::Vector3d(values[ix], values[iy], values[iz]);
        if (ialb >= 0) mesh.vertex_albedo[v] = values[ialb];
        if (rgb)
          mesh.vertex_albedo[v] = (values[ir] + values[ig] + values[ib]) / 3.0 / (rgb_bytes ? 255.0 : 1.0);
      }
    } else if (e.name == "face") {
      int iidx = -1, ialb = -1;
      for (size_t k = 0; k < e.properties.size(); ++k) {
        const PlyProperty& p = e.properties[k];
        if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) iidx = static_cast<int>(k);
        if (!p.is_list && p.name == "albedo") ialb = static_cast<int>(k);
      }
      if (iidx < 0) return FormatError(path + ": PLY face element lacks a 'vertex_indices' list");
      std::vector<int> polygon;
      for (size_t f = 0; f < e.count; ++f) {
        double albedo = 0;
        polygon.clear();
        for (size_t k = 0; k < e.properties.size(); ++k) {
          const PlyProperty& p = e.properties[k];
          double value = 0;
          if (p.is_list) {
            double n = 0;
            UMBRA_RETURN_IF_ERROR(reader.Read(p.count_type, &n));
            if (n < 0 || n > 1e6) return FormatError(fmt::format("{}: face {} has {} vertices", path, f, n));
            for (int i = 0; i < static_cast<int>(n); ++i) {
              UMBRA_RETURN_IF_ERROR(reader.Read(p.type, &value));
              if (static_cast<int>(k) == iidx) polygon.push_back(static_cast<int>(value));
            }
          } else {
            UMBRA_RETURN_IF_ERROR(reader.Read(p.type, &value));
            if (static_cast<int>(k) == ialb) albedo = value;
          }
        }
        if (polygon.size() < 3)
          return FormatError(
              fmt::format("{}: face {} has {} vertices, expected at least 3", path, f, polygon.size()));
        for (size_t i = 1; i + 1 < polygon.size(); ++i) {
          mesh.faces.emplace_back(polygon[0], polygon[i], polygon[i + 1]);
          if (ialb >= 0) mesh.face_albedo.push_back(albedo);
        }
      }
    } else {
      // Skip other elements value by value.
      for (size_t i = 0; i < e.count; ++i)
        for (const PlyProperty& p : e.properties) {
          double value = 0;
          if (p.is_list) {
            double n = 0;
            UMBRA_RETURN_IF_ERROR(reader.Read(p.count_type, &n));
            for (int j = 0; j < static_cast<int>(n); ++j) UMBRA_RETURN_IF_ERROR(reader.Read(p.type, &value));
          } else {
            UMBRA_RETURN_IF_ERROR(reader.Read(p.type, &value));
          }
        }
    }
  }
  if (!have_vertices) return FormatError(path + ": PLY file has no vertex element");
  return mesh;
}

// ---- OBJ -------------------------------------------------------------------------------------------------

Result<Mesh> ReadObj(const std::string& path, const std::string& data) {
  Mesh mesh;
  std::vector<double> albedo;
  bool any_colour = false;
  std::istringstream in(data);
  std::string line;
  int line_number = 0;
  std::vector<std::pair<int, std::vector<long long>>> faces;  // line number, raw indices
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string keyword;
    ls >> keyword;
    if (keyword == "v") {
      std::vector<double> values;
      std::string token;
      while (ls >> token) {
        char* end = nullptr;
        const double v = std::strtod(token.c_str(), &end);
        if (*end != '\0')
          return FormatError(fmt::format("{}: line {}: '{}' is not a number", path, line_number, token));
        values.push_back(v);
      }
      if (values.size() < 3)
        return FormatError(fmt::format("{}: line {}: vertex needs x y z", path, line_number));
      mesh.vertices.emplace_back(values[0], values[1], values[2]);
      const bool colour = values.size() >= 6;
      any_colour = any_colour || colour;
      albedo.push_back(colour ? (values[3] + values[4] + values[5]) / 3.0 : 1.0);
    } else if (keyword == "f") {
      std::vector<long long> idx;
      std::string token;
      while (ls >> token) {
        char* end = nullptr;
        const long long i = std::strtoll(token.c_str(), &end, 10);
        if (end == token.c_str() || (*end != '\0' && *end != '/') || i == 0)
          return FormatError(fmt::format("{}: line {}: bad face index '{}'", path, line_number, token));
        idx.push_back(i);
      }
      if (idx.size() < 3)
        return FormatError(fmt::format("{}: line {}: face has {} vertices, expected at least 3", path,
                                       line_number, idx.size()));
      // Negative indices count back from the vertices defined so far.
      for (long long& i : idx) i = i < 0 ? static_cast<long long>(mesh.vertices.size()) + i : i - 1;
      faces.emplace_back(line_number, idx);
    }
  }
  for (const auto& [ln, idx] : faces) {
    for (long long i : idx)
      if (i < 0 || i >= static_cast<long long>(mesh.vertices.size()))
        return FormatError(fmt::format("{}: line {}: face refers to vertex {} of {}", path, ln, i + 1,
                                       mesh.vertices.size()));
    for (size_t k = 1; k + 1 < idx.size(); ++k)
      mesh.faces.emplace_back(static_cast<int>(idx[0]), static_cast<int>(idx[k]),
                              static_cast<int>(idx[k + 1]));
  }
  if (any_colour) mesh.vertex_albedo = albedo;
  if (mesh.vertices.empty()) return FormatError(path + ": OBJ file has no vertices");
  return mesh;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

Result<Mesh> ReadMesh(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) return NotFoundError(path + ": file not found");
  if (fs::is_directory(path, ec)) return FormatError(path + ": is a folder, not a mesh file");
  UMBRA_RETURN_IF_ERROR(CheckRegularFile(path));
  std::ifstream in(path, std::ios::binary);
  if (!in) return IoError(path + ": cannot open");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string data = buffer.str();
  if (data.empty()) return FormatError(path + ": file is empty");
  Result<Mesh> mesh = [&]() -> Result<Mesh> {
    if (data.rfind("ply\n", 0) == 0 || data.rfind("ply\r\n", 0) == 0) return ReadPly(path, data);
    const std::string ext = Lower(fs::path(path).extension().string());
    if (ext == ".obj") return ReadObj(path, data);
    if (ext == ".ply") return FormatError(path + ": does not start with the PLY magic 'ply'");
    return FormatError(path + ": unknown mesh format (expected a .ply or .obj file)");
  }();
  if (!mesh.ok()) return mesh;
  Status valid = mesh->Validate();
  if (!valid.ok()) return valid.WithContext(path);
  return mesh;
}

Status WritePly(const Mesh& mesh, const std::string& path, bool binary) {
  Status valid = mesh.Validate();
  if (!valid.ok()) return valid.WithContext(path);
  const bool vertex_albedo = !mesh.vertex_albedo.empty();
  const bool face_albedo = !mesh.face_albedo.empty();
  std::string out;
  out += "ply\n";
  out += binary ? "format binary_little_endian 1.0\n" : "format ascii 1.0\n";
  out += "comment written by Umbra (wall coordinates, metres)\n";
  out += fmt::format("element vertex {}\n", mesh.num_vertices());
  out += "property double x\nproperty double y\nproperty double z\n";
  if (vertex_albedo) out += "property double albedo\n";
  out += fmt::format("element face {}\n", mesh.num_faces());
  out += "property list uchar int vertex_indices\n";
  if (face_albedo) out += "property double albedo\n";
  out += "end_header\n";
  auto put = [&out](const auto& value) {
    static_assert(std::endian::native == std::endian::little,
                  "binary PLY writer assumes a little-endian host");
    out.append(reinterpret_cast<const char*>(&value), sizeof(value));
  };
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const Eigen::Vector3d& p = mesh.vertices[v];
    if (binary) {
      put(p.x());
      put(p.y());
      put(p.z());
      if (vertex_albedo) put(mesh.vertex_albedo[v]);
    } else {
      out += fmt::format("{} {} {}", p.x(), p.y(), p.z());
      if (vertex_albedo) out += fmt::format(" {}", mesh.vertex_albedo[v]);
      out += '\n';
    }
  }
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3i& t = mesh.faces[f];
    if (binary) {
      put(std::uint8_t{3});
      put(std::int32_t{t[0]});
      put(std::int32_t{t[1]});
      put(std::int32_t{t[2]});
      if (face_albedo) put(mesh.face_albedo[f]);
    } else {
      out += fmt::format("3 {} {} {}", t[0], t[1], t[2]);
      if (face_albedo) out += fmt::format(" {}", mesh.face_albedo[f]);
      out += '\n';
    }
  }
  return WriteBytesAtomically(path, out);
}

}  // namespace umbra
