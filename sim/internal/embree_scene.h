// A triangle mesh in an Embree 3 BVH: occlusion and closest-hit queries for the renderer's visibility and
// the path tracer. Thread-safe queries after construction.
#pragma once

#include <embree3/rtcore.h>
#include <Eigen/Core>

#include "core/mesh.h"
#include "core/status.h"

namespace umbra::sim {

class EmbreeScene {
 public:
  EmbreeScene() = default;
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // (Re)builds the BVH over the mesh's triangles (vertex positions as they are now).
  Status Build(const Mesh& mesh);

  // True when the open segment from `from` to `to` hits a triangle (ends excluded by a relative margin).
  bool Occluded(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const;

  struct Hit {
    double distance = 0.0;
    int face = -1;
    double u = 0.0, v = 0.0;  // barycentric coordinates of vertices 1 and 2
  };
  // Closest triangle along the ray from `origin` in unit direction `dir`, beyond `t_min`.
  bool Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_min, Hit* hit) const;

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  void Release();
};

}  // namespace umbra::sim
