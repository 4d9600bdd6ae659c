// From a reconstructed volume to what a person looks at and what evaluation compares: the depth map (per
// wall-grid (x, y) the z of the strongest voxel, kept where it exceeds a fraction of the volume's peak),
// a triangle mesh of that surface, and the maximum-intensity projection along z.
// Images show the hidden scene as seen from the relay wall (so that text on a target facing the wall reads
// correctly): looking along +z with +y up, +x points to the left. Column 0 holds the largest x, row 0 the
// largest y.
#pragma once

#include <cstddef>
#include <vector>

#include "core/image.h"
#include "core/mesh.h"
#include "core/status.h"
#include "core/volume.h"

namespace umbra::recon {

// What surface.ply holds: the mesh of the depth map, or the marching-cubes isosurface of the volume.
enum class SurfaceMesh { kDepth, kIsosurface };
const char* SurfaceMeshName(SurfaceMesh mesh);

struct SurfaceOptions {
  double threshold =
      0.25;  // relative to the volume's maximum; columns whose maximum is below have no surface
  // Noise floor: a column's maximum at depth slice z counts only where it exceeds median + noise_sigmas *
  // 1.4826 MAD of the positive values of slice z (the slice's noise; the lowest such floor within
  // +-noise_window_m of depth, so that an object filling a slice does not raise its own floor). 0: off.
  double noise_sigmas = 6.0;
  double noise_window_m = 0.05;
  // A surface pixel needs this many of its 8 neighbours with a surface within neighbour_depth_m of its
  // depth (a surface is continuous; noise that passes the floor is isolated). 0: off.
  int min_neighbours = 3;
  double neighbour_depth_m = 0.02;
  bool subvoxel = true;  // refine the depth with a parabola through the maximum and its neighbours
  SurfaceMesh mesh = SurfaceMesh::kDepth;
  double iso_level = 0.5;  // kIsosurface: isovalue as a fraction of the volume's maximum
  Status Validate() const;
};

// `options` for a volume without noise (a fitted model sampled, ReconSummary::noise_free_volume): the noise
// floor and the isolation test are off, since the statistics they rest on describe noise.
SurfaceOptions NoiseFreeSurfaceOptions(SurfaceOptions options);

struct DepthMap {
  Image depth;                     // z in metres, NaN where there is no surface
  Image intensity;                 // the column maximum (the MIP), same raster
  std::vector<double> x, y;        // wall-grid coordinates of the columns and rows (x[ix], y[iy])
  std::vector<float> noise_floor;  // per depth slice (empty when off)
  int below_threshold = 0;         // columns without surface: maximum below threshold x peak
  int below_noise = 0;             // columns without surface: maximum below the noise floor
  int isolated = 0;                // columns without surface: too few neighbours at their depth
};

// The noise floor per depth slice of ExtractDepthMap (see SurfaceOptions::noise_sigmas).
std::vector<float> SliceNoiseFloor(const Volume& volume, double sigmas, double window_m);

// Column and row of the image holding wall-grid point (ix, iy).
inline int ImageCol(int ix, int nx) { return nx - 1 - ix; }
inline int ImageRow(int iy, int ny) { return ny - 1 - iy; }

DepthMap ExtractDepthMap(const Volume& volume, const SurfaceOptions& options);

// Two triangles per 2x2 block of valid depth pixels (one when three are valid), facing the wall (-z).
Mesh MeshFromDepthMap(const DepthMap& depth);

}  // namespace umbra::recon
