#include "recon/surface.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/median.h"
#include "recon/marching_cubes.h"

namespace umbra::recon {

const char* SurfaceMeshName(SurfaceMesh mesh) { return mesh == SurfaceMesh::kDepth ? "depth" : "isosurface"; }

Status SurfaceOptions::Validate() const {
  if (!(threshold >= 0 && threshold < 1))
    return InvalidArgumentError("threshold: expected a fraction in [0, 1)");
  if (!(noise_sigmas >= 0)) return InvalidArgumentError("noise sigmas: must be >= 0");
  if (!(noise_window_m >= 0)) return InvalidArgumentError("noise window: must be >= 0 metres");
  if (min_neighbours < 0 || min_neighbours > 8) return InvalidArgumentError("min neighbours: expected 0..8");
  if (!(neighbour_depth_m >= 0)) return InvalidArgumentError("neighbour depth: must be >= 0 metres");
  UMBRA_RETURN_IF_ERROR(IsosurfaceOptions{iso_level}.Validate());
  return Status::Ok();
}

std::vector<float> SliceNoiseFloor(const Volume& v, double sigmas, double window_m) {
  const size_t plane = static_cast<size_t>(v.nx) * v.ny;
  std::vector<float> level(v.nz), slice;
  slice.reserve(plane);
  for (int iz = 0; iz < v.nz; ++iz) {
    // The positive values only: methods that keep the positive part of a filtered volume (lct, fbp) leave
    // about half of a noise slice at zero, which would put the median and MAD at zero.
    slice.clear();
    for (size_t c = 0; c < plane; ++c)
      if (v.values[c * v.nz + iz] > 0) slice.push_back(v.values[c * v.nz + iz]);
    if (slice.empty()) {
      level[iz] = 0.0f;
      continue;
    }
    const float median = MedianInPlace(std::span<float>(slice));
    for (float& x : slice) x = std::abs(x - median);
    level[iz] = median + static_cast<float>(sigmas * 1.4826) * MedianInPlace(std::span<float>(slice));
  }
  const int w = v.nz > 1 ? static_cast<int>(std::lround(window_m / std::abs(v.voxel_size_z()))) : 0;
  std::vector<float> floor(v.nz);
  for (int iz = 0; iz < v.nz; ++iz) {
    float lo = level[iz];
    for (int k = std::max(0, iz - w); k <= std::min(v.nz - 1, iz + w); ++k) lo = std::min(lo, level[k]);
    floor[iz] = lo;
  }
  return floor;
}

SurfaceOptions NoiseFreeSurfaceOptions(SurfaceOptions options) {
  options.noise_sigmas = 0;
  options.min_neighbours = 0;
  return options;
}

DepthMap ExtractDepthMap(const Volume& v, const SurfaceOptions& options) {
  DepthMap d;
  d.depth = Image::Zeros(v.nx, v.ny);
  d.intensity = Image::Zeros(v.nx, v.ny);
  d.x = v.x;
  d.y = v.y;
  const float peak = v.max_value();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (options.noise_sigmas > 0 && v.nz > 0)
    d.noise_floor = SliceNoiseFloor(v, options.noise_sigmas, options.noise_window_m);
  for (int ix = 0; ix < v.nx; ++ix)
    for (int iy = 0; iy < v.ny; ++iy) {
      const float* col = &v.values[v.index(ix, iy, 0)];
      int best = 0;
      for (int iz = 1; iz < v.nz; ++iz)
        if (col[iz] > col[best]) best = iz;
      const int row = ImageRow(iy, v.ny), column = ImageCol(ix, v.nx);
      d.intensity.at(column, row) = col[best];
      const bool low = !(peak > 0) || col[best] < options.threshold * peak || col[best] <= 0;
      const bool noise = !d.noise_floor.empty() && !(col[best] > d.noise_floor[best]);
      if (low || noise) {
        d.depth.at(column, row) = nan;
        low ? ++d.below_threshold : ++d.below_noise;
        continue;
      }
      double z = v.z[best];
      if (options.subvoxel && best > 0 && best + 1 < v.nz) {
        const double a = col[best - 1], b = col[best], c = col[best + 1];
        const double den = a - 2 * b + c;
        if (den < 0) z += std::clamp(0.5 * (a - c) / den, -0.5, 0.5) * v.voxel_size_z();
      }
      d.depth.at(column, row) = static_cast<float>(z);
    }
  if (options.min_neighbours > 0) {
    const Image before = d.depth;
    for (int y = 0; y < before.height; ++y)
      for (int x = 0; x < before.width; ++x) {
        const float z = before.at(x, y);
        if (std::isnan(z)) continue;
        int support = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int u = x + dx, w = y + dy;
            if ((dx || dy) && u >= 0 && w >= 0 && u < before.width && w < before.height &&
                std::abs(before.at(u, w) - z) <= options.neighbour_depth_m)
              ++support;
          }
        if (support < options.min_neighbours) {
          d.depth.at(x, y) = nan;
          ++d.isolated;
        }
      }
  }
  return d;
}

Mesh MeshFromDepthMap(const DepthMap& d) {
  Mesh mesh;
  const int w = d.depth.width, h = d.depth.height;
  std::vector<int> index(static_cast<size_t>(w) * h, -1);
  for (int ix = 0; ix < w; ++ix)
    for (int iy = 0; iy < h; ++iy) {
      const float z = d.depth.at(ImageCol(ix, w), ImageRow(iy, h));
      if (std::isnan(z)) continue;
      index[static_cast<size_t>(ix) * h + iy] = mesh.num_vertices();
      mesh.vertices.emplace_back(d.x[ix], d.y[iy], z);
    }
  auto id = [&](int ix, int iy) { return index[static_cast<size_t>(ix) * h + iy]; };
  // Counter-clockwise seen from -z (the wall): (x, y) -> (x, y+1) -> (x+1, y) in a right-handed frame.
  auto add = [&](int a, int b, int c) {
    if (a >= 0 && b >= 0 && c >= 0) mesh.faces.emplace_back(a, b, c);
  };
  for (int ix = 0; ix + 1 < w; ++ix)
    for (int iy = 0; iy + 1 < h; ++iy) {
      const int a = id(ix, iy), b = id(ix + 1, iy), c = id(ix, iy + 1), e = id(ix + 1, iy + 1);
      const int valid = (a >= 0) + (b >= 0) + (c >= 0) + (e >= 0);
      if (valid == 4) {
        add(a, c, b);
        add(b, c, e);
      } else if (valid == 3) {
        if (a < 0) add(b, c, e);
        if (b < 0) add(a, c, e);
        if (c < 0) add(a, e, b);
        if (e < 0) add(a, c, b);
      }
    }
  return mesh;
}

}  // namespace umbra::recon
