#include "recon/synthesis/front_of_field.h"

#include <algorithm>
#include <cmath>

#include "recon/surface.h"

namespace umbra::recon::synthesis {

double FrontDepth(const BlobField& field, double x, double y, double z0, double z1, double step) {
  double prev = z0;
  for (double z = z0; z <= z1; z += step) {
    if (field.Value(Eigen::Vector3d(x, y, z)) > field.level()) {
      double lo = prev, hi = z;
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (lo + hi);
        (field.Value(Eigen::Vector3d(x, y, mid)) > field.level() ? hi : lo) = mid;
      }
      return 0.5 * (lo + hi);
    }
    prev = z;
  }
  return NAN;
}

Image FrontAlbedoMap(const BlobField& field, const Volume& grid) {
  Image map{grid.nx, grid.ny, std::vector<float>(static_cast<size_t>(grid.nx) * grid.ny, NAN)};
  if (grid.nz < 1) return map;
  const double step = 0.25 * std::max(grid.voxel_size_z(), 1e-4);
#pragma omp parallel for schedule(dynamic, 1)
  for (int ix = 0; ix < grid.nx; ++ix)
    for (int iy = 0; iy < grid.ny; ++iy) {
      const double x = grid.x[ix], y = grid.y[iy];
      const double z = FrontDepth(field, x, y, grid.z.front(), grid.z.back(), step);
      if (std::isfinite(z))
        map.at(ImageCol(ix, grid.nx), ImageRow(iy, grid.ny)) =
            static_cast<float>(field.Albedo(Eigen::Vector3d(x, y, z), nullptr));
    }
  return map;
}

}  // namespace umbra::recon::synthesis
