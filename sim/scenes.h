// Built-in hidden scenes and mesh files placed in front of the relay wall (wall z = 0, scene at z > 0).
// Built-ins are centred on the wall axis at depth_m, face the wall (normals toward -z) and are size_m across
// (letters and the mannequin: size_m tall). tilt_deg rotates about the vertical (y) axis through the scene
// centre, then offset translates. Mesh files (PLY/OBJ) are in wall coordinates already: only tilt (about the
// bounding-box centre), offset and albedo (when set explicitly) are applied.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/status.h"

namespace umbra::sim {

struct SceneOptions {
  double depth_m = 0.5;  // distance of the scene centre from the wall
  double size_m = 0.5;   // extent of the scene
  double tilt_deg = 0.0;
  Eigen::Vector3d offset{0, 0, 0};
  double albedo = 1.0;
  bool override_file_albedo = false;  // apply `albedo` to meshes read from files too
  Material material{};                // BRDF of built-ins (and of files when override_material)
  bool override_file_material = false;
  // Refine built-ins until no edge is longer than this (0: the natural coarse tessellation; the renderer
  // subdivides for accuracy by itself, refinement only matters to optimisers that move vertices).
  double max_edge_m = 0.0;
  int sphere_subdivisions = 3;  // icosphere level of sphere, bowl and the mannequin's round parts
  Status Validate() const;
};

// "builtin:T", "builtin:S", "builtin:L", "builtin:plate", "builtin:sphere", "builtin:bowl",
// "builtin:mannequin", or a .ply / .obj path. The letters face the wall and read correctly seen from it (the
// pictures' view): S's upper stroke and L's upright on the reader's left, at +x.
Result<Mesh> MakeScene(const std::string& spec, const SceneOptions& options);

// The names after "builtin:" MakeScene accepts.
std::vector<std::string> BuiltinSceneNames();

// Splits every triangle into four until no edge is longer than max_edge_m (albedo kept per face/vertex).
Mesh RefineMesh(const Mesh& mesh, double max_edge_m);

}  // namespace umbra::sim
