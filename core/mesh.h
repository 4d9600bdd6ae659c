// Mesh: a triangle mesh in wall coordinates (metres) with albedo and a BRDF, the scene representation shared
// by the simulator, the analysis-by-synthesis reconstruction and the evaluation.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/status.h"

namespace umbra {

enum class BrdfModel {
  kLambertian,  // rho / pi
  kBlinnPhong,  // rho / pi * (1 - ks) + ks * (n+2)/(2 pi) cos^n(half angle), n = shininess
  kGgx,         // rho / pi * (1 - ks) + ks * microfacet GGX (Walter et al. 2007) of `roughness`
};

const char* BrdfModelName(BrdfModel model);

struct Material {
  BrdfModel brdf = BrdfModel::kLambertian;
  double specular = 0.0;    // weight ks of the glossy lobe in [0, 1]
  double shininess = 50.0;  // Blinn-Phong exponent
  double roughness = 0.3;   // GGX alpha
};

struct Mesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;  // counter-clockwise seen from the side the normal points to
  // Albedo: per vertex (interpolated), or per face, or `albedo` everywhere when both are empty.
  std::vector<double> vertex_albedo;
  std::vector<double> face_albedo;
  double albedo = 1.0;
  Material material;

  int num_vertices() const { return static_cast<int>(vertices.size()); }
  int num_faces() const { return static_cast<int>(faces.size()); }
  Eigen::Vector3d face_normal(int f) const;  // unit normal (right-hand rule)
  double face_area(int f) const;
  double face_albedo_at(int f) const;  // mean albedo over the face
  double total_area() const;
  void bounding_box(Eigen::Vector3d* lo, Eigen::Vector3d* hi) const;

  // Appends another mesh (vertex indices shifted); albedo becomes per face where they differ.
  void Append(const Mesh& other);
  void Translate(const Eigen::Vector3d& offset);
  // Rotates about `centre` by the rotation matrix R.
  void Rotate(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& centre);
  void Scale(double factor, const Eigen::Vector3d& centre);
  // Flips face orientation (normals point the other way).
  void FlipFaces();

  // Indices in range, albedo sizes consistent, no degenerate faces when `allow_degenerate` is false.
  Status Validate(bool allow_degenerate = true) const;
};

}  // namespace umbra
