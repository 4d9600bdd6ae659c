// The cell walk every marching-cubes mesher in recon shares (recon/marching_cubes.h for volumes,
// recon/synthesis/level_set_mesh.h for the blob field): per cube of 2x2x2 grid nodes, the corner case
// selects MarchingCubesTable()'s triangles; each vertex is made once per grid edge, shared by every cube that
// has that edge. How a vertex is placed on its edge is the caller's.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "recon/marching_cubes.h"

namespace umbra::recon {

// Corners joined by cube edge e: the k-th corner (k = 0..3 in order) with bit `axis` clear (e = 4 axis + k),
// and that corner with the bit set.
inline std::array<int, 2> EdgeCorners(int e) {
  const int axis = e / 4, k = e % 4;
  int found = 0;
  for (int c = 0; c < 8; ++c)
    if (!(c & (1 << axis)) && found++ == k) return {c, c | (1 << axis)};
  return {0, 0};
}

// Walks the cells of an nx x ny x nz node grid in x, y, z order. `above(ix, iy, iz)`: is that node above the
// level. `make_vertex(a, b, axis)`: places the vertex on the edge from node a to node b (b = a + 1 along
// `axis`) and returns its index; called once per crossed edge, in the order the faces first need them.
// Appends the triangles to `faces`.
template <typename Above, typename MakeVertex>
void MarchCells(int nx, int ny, int nz, Above above, MakeVertex make_vertex,
                std::vector<Eigen::Vector3i>* faces) {
  if (nx < 2 || ny < 2 || nz < 2) return;
  const auto& table = MarchingCubesTable();
  std::array<std::array<int, 2>, 12> edge_corners;
  for (int e = 0; e < 12; ++e) edge_corners[e] = EdgeCorners(e);
  // Vertex index per (lower node, axis) of a grid edge, -1 until made.
  std::vector<int> vertex_of(static_cast<size_t>(nx) * ny * nz * 3, -1);
  auto vertex = [&](int ix, int iy, int iz, int e) {
    const auto [ca, cb] = edge_corners[e];
    const Eigen::Vector3i a(ix + (ca & 1), iy + ((ca >> 1) & 1), iz + ((ca >> 2) & 1));
    const int axis = e / 4;
    int& id = vertex_of[((static_cast<size_t>(a.x()) * ny + a.y()) * nz + a.z()) * 3 + axis];
    if (id < 0)
      id = make_vertex(a, Eigen::Vector3i(ix + (cb & 1), iy + ((cb >> 1) & 1), iz + ((cb >> 2) & 1)), axis);
    return id;
  };
  for (int ix = 0; ix + 1 < nx; ++ix)
    for (int iy = 0; iy + 1 < ny; ++iy)
      for (int iz = 0; iz + 1 < nz; ++iz) {
        int mask = 0;
        for (int c = 0; c < 8; ++c)
          if (above(ix + (c & 1), iy + ((c >> 1) & 1), iz + ((c >> 2) & 1))) mask |= 1 << c;
        for (const auto& tri : table[mask])
          faces->emplace_back(vertex(ix, iy, iz, tri[0]), vertex(ix, iy, iz, tri[1]),
                              vertex(ix, iy, iz, tri[2]));
      }
}

}  // namespace umbra::recon
