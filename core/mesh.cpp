#include "core/mesh.h"

#include <fmt/format.h>
#include <Eigen/Geometry>

namespace umbra {

const char* BrdfModelName(BrdfModel model) {
  switch (model) {
    case BrdfModel::kLambertian:
      return "lambertian";
    case BrdfModel::kBlinnPhong:
      return "blinn_phong";
    case BrdfModel::kGgx:
      return "ggx";
  }
  return "unknown";
}

Eigen::Vector3d Mesh::face_normal(int f) const {
  const Eigen::Vector3i& t = faces[f];
  const Eigen::Vector3d n = (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
  const double len = n.norm();
  return len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
}

double Mesh::face_area(int f) const {
  const Eigen::Vector3i& t = faces[f];
  return 0.5 * (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).norm();
}

double Mesh::face_albedo_at(int f) const {
  if (!face_albedo.empty()) return face_albedo[f];
  if (!vertex_albedo.empty()) {
    const Eigen::Vector3i& t = faces[f];
    return (vertex_albedo[t[0]] + vertex_albedo[t[1]] + vertex_albedo[t[2]]) / 3.0;
  }
  return albedo;
}

double Mesh::total_area() const {
  double a = 0;
  for (int f = 0; f < num_faces(); ++f) a += face_area(f);
  return a;
}

void Mesh::bounding_box(Eigen::Vector3d* lo, Eigen::Vector3d* hi) const {
  *lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  *hi = -*lo;
  for (const auto& v : vertices) {
    *lo = lo->cwiseMin(v);
    *hi = hi->cwiseMax(v);
  }
}

void Mesh::Append(const Mesh& other) {
  const int offset = num_vertices();
  const bool per_face = !face_albedo.empty() || !other.face_albedo.empty() || albedo != other.albedo ||
                        !vertex_albedo.empty() || !other.vertex_albedo.empty();
  if (per_face && face_albedo.empty()) {
    std::vector<double> fa(faces.size());
    for (int f = 0; f < num_faces(); ++f) fa[f] = face_albedo_at(f);
    face_albedo = std::move(fa);
  }
  for (const auto& v : other.vertices) vertices.push_back(v);
  for (int f = 0; f < other.num_faces(); ++f) {
    faces.push_back(other.faces[f] + Eigen::Vector3i::Constant(offset));
    if (per_face) face_albedo.push_back(other.face_albedo_at(f));
  }
  vertex_albedo.clear();
}

void Mesh::Translate(const Eigen::Vector3d& offset) {
  for (auto& v : vertices) v += offset;
}

void Mesh::Rotate(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& centre) {
  for (auto& v : vertices) v = centre + rotation * (v - centre);
}

void Mesh::Scale(double factor, const Eigen::Vector3d& centre) {
  for (auto& v : vertices) v = centre + factor * (v - centre);
}

void Mesh::FlipFaces() {
  for (auto& f : faces) std::swap(f[1], f[2]);
}

Status Mesh::Validate(bool allow_degenerate) const {
  for (int f = 0; f < num_faces(); ++f) {
    for (int k = 0; k < 3; ++k)
      if (faces[f][k] < 0 || faces[f][k] >= num_vertices())
        return InvalidArgumentError(
            fmt::format("mesh: face {} refers to vertex {} of {}", f, faces[f][k], num_vertices()));
    if (!allow_degenerate && !(face_area(f) > 0.0))
      return InvalidArgumentError(fmt::format("mesh: face {} is degenerate", f));
  }
  for (const auto& v : vertices)
    if (!v.allFinite()) return InvalidArgumentError("mesh: a vertex is not finite");
  if (!vertex_albedo.empty() && vertex_albedo.size() != vertices.size())
    return InvalidArgumentError("mesh: vertex albedo count differs from the vertex count");
  if (!face_albedo.empty() && face_albedo.size() != faces.size())
    return InvalidArgumentError("mesh: face albedo count differs from the face count");
  return Status::Ok();
}

}  // namespace umbra
