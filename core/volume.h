// Volume: a reconstruction on a regular voxel grid in wall coordinates (DESIGN.md section 3: `volume.h5`).
#pragma once

#include <array>
#include <vector>

#include "core/status.h"

namespace umbra {

// Axis-aligned box in metres.
struct Bounds {
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0, zmin = 0, zmax = 0;
};

struct Volume {
  int nx = 0, ny = 0, nz = 0;
  std::vector<float> values;    // x-major, z fastest: values[(ix * ny + iy) * nz + iz], the (X, Y, Z) layout
  std::vector<double> x, y, z;  // voxel centre coordinates (metres)

  // A zero volume of nx x ny x nz voxels filling `bounds` (centres at cell centres).
  static Volume Zeros(const Bounds& bounds, int nx, int ny, int nz);

  size_t index(int ix, int iy, int iz) const { return (static_cast<size_t>(ix) * ny + iy) * nz + iz; }
  float& at(int ix, int iy, int iz) { return values[index(ix, iy, iz)]; }
  float at(int ix, int iy, int iz) const { return values[index(ix, iy, iz)]; }
  double voxel_size_x() const { return nx > 1 ? x[1] - x[0] : 0.0; }
  double voxel_size_y() const { return ny > 1 ? y[1] - y[0] : 0.0; }
  double voxel_size_z() const { return nz > 1 ? z[1] - z[0] : 0.0; }
  float max_value() const;

  Status Validate() const;
};

}  // namespace umbra
