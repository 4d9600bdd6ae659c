#include "sim/scenes.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <utility>

#include "core/mesh_io.h"
#include "core/units.h"

namespace umbra::sim {

Status SceneOptions::Validate() const {
  if (!(depth_m > 0.0))
    return InvalidArgumentError("scene: depth must be positive (the scene lies at z > 0)");
  if (!(size_m > 0.0)) return InvalidArgumentError("scene: size must be positive");
  if (!std::isfinite(tilt_deg) || !offset.allFinite())
    return InvalidArgumentError("scene: tilt/offset not finite");
  if (!(albedo >= 0.0)) return InvalidArgumentError("scene: albedo must be non-negative");
  if (!(max_edge_m >= 0.0)) return InvalidArgumentError("scene: max_edge_m must be non-negative");
  if (sphere_subdivisions < 0 || sphere_subdivisions > 8)
    return InvalidArgumentError("scene: sphere_subdivisions must be in [0, 8]");
  if (material.specular < 0.0 || material.specular > 1.0)
    return InvalidArgumentError("scene: specular weight must be in [0, 1]");
  return Status::Ok();
}

namespace {

// An axis-aligned rectangle in the plane z = depth, facing the wall (normal -z).
void AddRectangle(Mesh* mesh, double x0, double x1, double y0, double y1, double z) {
  const int base = mesh->num_vertices();
  mesh->vertices.push_back({x0, y0, z});
  mesh->vertices.push_back({x1, y0, z});
  mesh->vertices.push_back({x1, y1, z});
  mesh->vertices.push_back({x0, y1, z});
  // (v1 - v0) x (v3 - v0) = +x cross +y = +z: wind the other way for -z.
  mesh->faces.push_back({base, base + 2, base + 1});
  mesh->faces.push_back({base, base + 3, base + 2});
}

// A latitude-longitude patch of a sphere (polar angle measured from +z up to theta_max), outward normals
// (inward when `inward`). Poles are closed with triangle fans.
Mesh SpherePatch(const Eigen::Vector3d& centre, const Eigen::Vector3d& radii, double theta_max, int rings,
                 int segments, bool inward) {
  Mesh mesh;
  const bool full = theta_max >= kPi - 1e-12;
  mesh.vertices.push_back(centre + Eigen::Vector3d(0, 0, radii.z()));  // pole at +z
  for (int r = 1; r <= rings; ++r) {
    const double theta = theta_max * r / rings;
    if (full && r == rings) break;
    for (int k = 0; k < segments; ++k) {
      const double phi = 2.0 * kPi * k / segments;
      mesh.vertices.push_back(centre + Eigen::Vector3d(radii.x() * std::sin(theta) * std::cos(phi),
                                                       radii.y() * std::sin(theta) * std::sin(phi),
                                                       radii.z() * std::cos(theta)));
    }
  }
  const int ring_count = full ? rings - 1 : rings;
  auto idx = [segments](int ring, int k) { return 1 + (ring - 1) * segments + (k % segments); };
  // Outward winding: looking from outside, counter-clockwise.
  for (int k = 0; k < segments; ++k) mesh.faces.push_back({0, idx(1, k), idx(1, k + 1)});
  for (int r = 1; r < ring_count; ++r)
    for (int k = 0; k < segments; ++k) {
      mesh.faces.push_back({idx(r, k), idx(r + 1, k), idx(r + 1, k + 1)});
      mesh.faces.push_back({idx(r, k), idx(r + 1, k + 1), idx(r, k + 1)});
    }
  if (full) {
    const int south = mesh.num_vertices();
    mesh.vertices.push_back(centre - Eigen::Vector3d(0, 0, radii.z()));
    for (int k = 0; k < segments; ++k)
      mesh.faces.push_back({idx(ring_count, k), south, idx(ring_count, k + 1)});
  }
  // Make the winding agree with the wanted orientation (checked on the first face against the centre).
  const Eigen::Vector3i& f = mesh.faces[segments];
  const Eigen::Vector3d n = mesh.face_normal(segments);
  const Eigen::Vector3d out = mesh.vertices[f[0]] - centre;
  if ((n.dot(out) < 0) != inward) mesh.FlipFaces();
  return mesh;
}

Mesh Sphere(const Eigen::Vector3d& centre, const Eigen::Vector3d& radii, int level) {
  const int rings = 4 << level;
  return SpherePatch(centre, radii, kPi, rings, 2 * rings, false);
}

// A stroke of a letter in reading coordinates as seen from the wall (the pictures' view, core/figure_axes.h):
// u to the viewer's right, which is -x, and v up (+y). Letters built this way read correctly in the pictures
// and face the wall, like text on a real target that faces it.
void AddStroke(Mesh* mesh, double u0, double u1, double v0, double v1, double z) {
  AddRectangle(mesh, -u1, -u0, v0, v1, z);
}

Mesh Letter(char letter, double size, double depth) {
  Mesh mesh;
  const double h = size, t = size / 5.0, w = 0.6 * h;
  if (letter == 'T') {
    AddStroke(&mesh, -h / 2, h / 2, h / 2 - t, h / 2, depth);
    AddStroke(&mesh, -t / 2, t / 2, -h / 2, h / 2 - t, depth);
  } else if (letter == 'L') {  // the foot points to the reader's right
    AddStroke(&mesh, -w / 2, -w / 2 + t, -h / 2 + t, h / 2, depth);
    AddStroke(&mesh, -w / 2, w / 2, -h / 2, -h / 2 + t, depth);
  } else {  // 'S' from five strokes: upper stroke on the reader's left, lower on the right
    AddStroke(&mesh, -w / 2, w / 2, h / 2 - t, h / 2, depth);
    AddStroke(&mesh, -w / 2, -w / 2 + t, t / 2, h / 2 - t, depth);
    AddStroke(&mesh, -w / 2, w / 2, -t / 2, t / 2, depth);
    AddStroke(&mesh, w / 2 - t, w / 2, -h / 2 + t, -t / 2, depth);
    AddStroke(&mesh, -w / 2, w / 2, -h / 2, -h / 2 + t, depth);
  }
  return mesh;
}

// A standing figure of ellipsoids (head, torso, pelvis, arms, legs), `height` tall, centred at z = depth.
Mesh Mannequin(double height, double depth, int level) {
  const double H = height;
  struct Part {
    Eigen::Vector3d centre, radii;
  };
  const Part parts[] = {
      {{0, 0.43 * H, 0}, {0.06 * H, 0.07 * H, 0.06 * H}},            // head
      {{0, 0.34 * H, 0}, {0.025 * H, 0.04 * H, 0.025 * H}},          // neck
      {{0, 0.17 * H, 0}, {0.13 * H, 0.15 * H, 0.07 * H}},            // torso
      {{0, 0.0, 0}, {0.11 * H, 0.07 * H, 0.065 * H}},                // pelvis
      {{-0.17 * H, 0.12 * H, 0}, {0.035 * H, 0.18 * H, 0.035 * H}},  // arms
      {{0.17 * H, 0.12 * H, 0}, {0.035 * H, 0.18 * H, 0.035 * H}},
      {{-0.06 * H, -0.27 * H, 0}, {0.05 * H, 0.23 * H, 0.05 * H}},  // legs
      {{0.06 * H, -0.27 * H, 0}, {0.05 * H, 0.23 * H, 0.05 * H}},
  };
  Mesh mesh;
  for (const Part& p : parts) {
    // Long axis along y: build along z and rotate.
    Mesh part = Sphere(Eigen::Vector3d::Zero(), Eigen::Vector3d(p.radii.x(), p.radii.z(), p.radii.y()),
                       std::max(level - 1, 0));
    part.Rotate(Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix(),
                Eigen::Vector3d::Zero());
    part.Translate(p.centre + Eigen::Vector3d(0, 0, depth));
    mesh.Append(part);
  }
  return mesh;
}

void Place(Mesh* mesh, const Eigen::Vector3d& centre, const SceneOptions& o) {
  if (o.tilt_deg != 0.0)
    mesh->Rotate(Eigen::AngleAxisd(o.tilt_deg * kPi / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                 centre);
  mesh->Translate(o.offset);
}

}  // namespace

std::vector<std::string> BuiltinSceneNames() {
  return {"T", "S", "L", "plate", "sphere", "bowl", "mannequin"};
}

Mesh RefineMesh(const Mesh& input, double max_edge_m) {
  Mesh mesh = input;
  if (!(max_edge_m > 0.0)) return mesh;
  for (int pass = 0; pass < 16; ++pass) {
    double longest = 0.0;
    for (const auto& f : mesh.faces)
      for (int k = 0; k < 3; ++k)
        longest = std::max(longest, (mesh.vertices[f[k]] - mesh.vertices[f[(k + 1) % 3]]).norm());
    if (longest <= max_edge_m) break;
    Mesh out;
    out.vertices = mesh.vertices;
    out.vertex_albedo = mesh.vertex_albedo;
    out.albedo = mesh.albedo;
    out.material = mesh.material;
    std::map<std::pair<int, int>, int> midpoints;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = midpoints.find(key);
      if (it != midpoints.end()) return it->second;
      const int id = out.num_vertices();
      out.vertices.push_back(0.5 * (mesh.vertices[a] + mesh.vertices[b]));
      if (!out.vertex_albedo.empty())
        out.vertex_albedo.push_back(0.5 * (mesh.vertex_albedo[a] + mesh.vertex_albedo[b]));
      midpoints.emplace(key, id);
      return id;
    };
    for (int f = 0; f < mesh.num_faces(); ++f) {
      const Eigen::Vector3i& t = mesh.faces[f];
      const int ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
      out.faces.push_back({t[0], ab, ca});
      out.faces.push_back({ab, t[1], bc});
      out.faces.push_back({ca, bc, t[2]});
      out.faces.push_back({ab, bc, ca});
      if (!mesh.face_albedo.empty())
        for (int k = 0; k < 4; ++k) out.face_albedo.push_back(mesh.face_albedo[f]);
    }
    mesh = std::move(out);
  }
  return mesh;
}

Result<Mesh> MakeScene(const std::string& spec, const SceneOptions& options) {
  UMBRA_RETURN_IF_ERROR(options.Validate());
  const std::string prefix = "builtin:";
  if (spec.rfind(prefix, 0) != 0) {
    UMBRA_ASSIGN_OR_RETURN(Mesh mesh, ReadMesh(spec));
    if (mesh.num_faces() == 0) return FormatError(spec + ": mesh has no faces");
    if (options.override_file_albedo) {
      mesh.vertex_albedo.clear();
      mesh.face_albedo.clear();
      mesh.albedo = options.albedo;
    }
    if (options.override_file_material) mesh.material = options.material;
    Eigen::Vector3d lo, hi;
    mesh.bounding_box(&lo, &hi);
    Place(&mesh, 0.5 * (lo + hi), options);
    return mesh;
  }
  const std::string name = spec.substr(prefix.size());
  const double d = options.depth_m, s = options.size_m;
  const Eigen::Vector3d centre(0, 0, d);
  Mesh mesh;
  if (name == "T" || name == "S" || name == "L") {
    mesh = Letter(name[0], s, d);
  } else if (name == "plate") {
    AddRectangle(&mesh, -s / 2, s / 2, -s / 2, s / 2, d);
  } else if (name == "sphere") {
    mesh = Sphere(centre, Eigen::Vector3d::Constant(s / 2), options.sphere_subdivisions);
  } else if (name == "bowl") {
    // The far half of a sphere of diameter s centred at depth: rim toward the wall, inside facing it.
    const int rings = 2 << options.sphere_subdivisions;
    mesh = SpherePatch(centre, Eigen::Vector3d::Constant(s / 2), kPi / 2, rings, 4 * rings, true);
  } else if (name == "mannequin") {
    mesh = Mannequin(s, d, options.sphere_subdivisions);
  } else {
    std::string names;
    for (const auto& n : BuiltinSceneNames()) names += (names.empty() ? "" : ", ") + n;
    return NotFoundError(fmt::format("scene '{}': no such built-in (known: {})", spec, names));
  }
  mesh.albedo = options.albedo;
  mesh.material = options.material;
  mesh = RefineMesh(mesh, options.max_edge_m);
  Place(&mesh, centre, options);
  return mesh;
}

}  // namespace umbra::sim
