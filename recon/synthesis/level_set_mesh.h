// The triangle mesh of a blob field's level set {f = level}, and the chain rule from vertex gradients to
// blob-parameter gradients.
// Meshing: f is sampled on a regular grid over the blobs' support and polygonised with the marching-cubes
// case table of recon/marching_cubes.h (outward orientation: normals point out of {f > level}, so a
// surface facing the wall has normals toward -z, as the one-sided renderer needs). Each vertex is then
// placed on the exact level set along its grid edge (safeguarded Newton on f, not linear interpolation), so
// coarse grids give accurate surfaces.
// Derivatives: a vertex x on the grid edge of direction e moves along e with the field:
//   f(x(theta)) = level  =>  dx/dtheta = -e (df/dtheta) / (grad f . e).
// Its normal component is the level-set velocity -grad f (df/dtheta) / |grad f|^2 of the paper; keeping the
// tangential part on the edge makes the derivative exact for the discrete mesh (what L-BFGS needs and what
// finite differences check).
// Faces that no wall point can see (every wall point behind their plane) contribute nothing to the
// three-bounce transport (clamped cosines) and are dropped when `facing_points` are given.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/mesh.h"
#include "core/status.h"
#include "core/volume.h"
#include "recon/synthesis/blob_field.h"

namespace umbra::recon::synthesis {

struct LevelSetMeshOptions {
  double spacing = 0.01;  // grid spacing (metres)
  // Wall points (laser and sensor); faces with all of them behind their plane are dropped. Empty: keep all.
  std::vector<Eigen::Vector3d> facing_points;
  int root_iterations = 8;
  Status Validate() const;
};

struct LevelSetMesh {
  Mesh mesh;
  std::vector<std::int8_t> vertex_axis;      // grid edge direction of each vertex (0 x, 1 y, 2 z)
  std::vector<Eigen::Vector3d> vertex_grad;  // grad f at each vertex
  Volume samples;                            // f on the grid
  long faces_before_culling = 0;
};

LevelSetMesh MeshLevelSet(const BlobField& field, const LevelSetMeshOptions& options);

// Adds dL/dtheta (kParamsPerBlob per blob) for the vertex gradient dL/dx of the mesh to `grad`.
void ChainVertexGradient(const BlobField& field, const LevelSetMesh& mesh,
                         const std::vector<Eigen::Vector3d>& dL_dvertices, double* grad);

// Total area of the mesh and (when non-null) its gradient with respect to every vertex; with `projection`
// (a unit vector d) the area projected along d instead, sum_faces |n_f . d| / 2.
double MeshArea(const Mesh& mesh, std::vector<Eigen::Vector3d>* dA_dvertices,
                const Eigen::Vector3d* projection = nullptr);

}  // namespace umbra::recon::synthesis
