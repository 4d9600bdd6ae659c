#include "core/volume.h"

#include <fmt/format.h>
#include <algorithm>

#include "core/scan_geometry.h"

namespace umbra {

namespace {
std::vector<double> Centres(double lo, double hi, int n) {
  std::vector<double> c(n);
  for (int i = 0; i < n; ++i) c[i] = lo + (i + 0.5) * (hi - lo) / n;
  return c;
}
}  // namespace

Volume Volume::Zeros(const Bounds& b, int nx, int ny, int nz) {
  Volume v;
  v.nx = nx;
  v.ny = ny;
  v.nz = nz;
  v.values.assign(static_cast<size_t>(nx) * ny * nz, 0.0f);
  v.x = Centres(b.xmin, b.xmax, nx);
  v.y = Centres(b.ymin, b.ymax, ny);
  v.z = Centres(b.zmin, b.zmax, nz);
  return v;
}

float Volume::max_value() const {
  return values.empty() ? 0.0f : *std::max_element(values.begin(), values.end());
}

Status Volume::Validate() const {
  if (nx <= 0 || ny <= 0 || nz <= 0) return InvalidArgumentError("volume: dimensions must be positive");
  if (values.size() != static_cast<size_t>(nx) * ny * nz)
    return InvalidArgumentError(
        fmt::format("volume: {} values for {}x{}x{} voxels", values.size(), nx, ny, nz));
  if (x.size() != static_cast<size_t>(nx) || y.size() != static_cast<size_t>(ny) ||
      z.size() != static_cast<size_t>(nz))
    return InvalidArgumentError("volume: coordinate arrays do not match the dimensions");
  return Status::Ok();
}

}  // namespace umbra
