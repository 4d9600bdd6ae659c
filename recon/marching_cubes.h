// Marching cubes (Lorensen & Cline, "Marching cubes: a high resolution 3D surface construction algorithm",
// SIGGRAPH 1987): the triangle mesh of the isosurface {f = iso} of a volume sampled at voxel centres.
// Per cube of 2x2x2 voxel centres, the corners above `iso` select one of 256 cases; each case's triangles
// join points on the cube edges whose ends lie on different sides, linearly interpolated. The case table is
// built here (not copied) by walking the cube faces: on every face the crossing points are joined into
// directed segments around the corners above `iso` (an ambiguous face, two diagonal corners above, cuts
// each of them off alone, so neighbouring cubes agree and the mesh has no holes), the segments chain into
// loops and each loop is fanned into triangles. Winding: counter-clockwise seen from the side below `iso`,
// so face normals point out of the high region (toward the wall, -z, on a surface that faces it).
// Vertices on a cube edge are shared by every cube that has that edge.
#pragma once

#include <array>
#include <vector>

#include "core/mesh.h"
#include "core/status.h"
#include "core/volume.h"

namespace umbra::recon {

// Triangles (as triples of cube-edge indices 0..11) of each of the 256 corner cases. Corner c is at offset
// (c & 1, (c >> 1) & 1, (c >> 2) & 1); edge 4 * axis + k joins the k-th corner with bit `axis` clear to
// its neighbour along `axis`.
const std::array<std::vector<std::array<int, 3>>, 256>& MarchingCubesTable();

// The isosurface {f = isovalue} (absolute), in the volume's coordinates. Empty when nothing crosses.
Mesh MarchingCubes(const Volume& volume, float isovalue);

struct IsosurfaceOptions {
  double level = 0.5;  // isovalue as a fraction of the volume's maximum (as the depth map's threshold)
  Status Validate() const;
};

// MarchingCubes at level * max; empty when the volume has no positive value.
Mesh ExtractIsosurface(const Volume& volume, const IsosurfaceOptions& options);

}  // namespace umbra::recon
