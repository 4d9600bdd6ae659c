// Internal to recon (compiled with OpenMP): the direct ellipsoidal sum of backprojection and phasor RSD.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "core/progress_callback.h"
#include "core/volume.h"
#include "recon/preprocess.h"

namespace umbra::recon {

// The direct ellipsoidal sum shared by bp and the phasor method's pair-wise RSD: for every voxel column
// (ix, iy) of `vol`, acc[iz] = sum over measurements m of samples(m) (T per bin: float histograms or complex
// phasor fields) at path |x - l_m| + |x - s_m|, linearly interpolated; then store(ix, iy, acc). Reports the
// voxel columns done as `stage` through `progress`.
template <typename T, typename Samples, typename Store>
void SumOverEllipsoids(const PreparedCapture& prep, const Volume& vol, int threads, Samples samples,
                       Store store, const ProgressCallback& progress, const std::string& stage) {
  const ScanGeometry& g = prep.geometry;
  const int n = prep.num_measurements(), bins = prep.time.bins, nz = vol.nz;
  const float inv_dp = static_cast<float>(1.0 / prep.time.bin_width_m());
  // Continuous bin position of path d: (d - p0) / dp - 0.5 (bin i is centred on i).
  const float off = static_cast<float>(prep.time.path_start_m() / prep.time.bin_width_m() + 0.5);
  const std::vector<float> zs(vol.z.begin(), vol.z.end());
  std::vector<Eigen::Vector3f> ls(n), ss(n);
  for (int m = 0; m < n; ++m) {
    const MeasurementPair p = g.pair(m);
    ls[m] = g.laser_points[p.laser].cast<float>();
    ss[m] = g.sensor_points[p.sensor].cast<float>();
  }
  ProgressCounter columns(progress, stage, static_cast<long>(vol.nx) * vol.ny);
#pragma omp parallel for collapse(2) schedule(dynamic, 4) num_threads(threads)
  for (int ix = 0; ix < vol.nx; ++ix)
    for (int iy = 0; iy < vol.ny; ++iy) {
      const float x = static_cast<float>(vol.x[ix]), y = static_cast<float>(vol.y[iy]);
      std::vector<T> acc(nz, T(0));
      for (int m = 0; m < n; ++m) {
        const T* h = samples(m);
        const float lx = x - ls[m].x(), ly = y - ls[m].y(), lz = ls[m].z();
        const float sx = x - ss[m].x(), sy = y - ss[m].y(), sz = ss[m].z();
        const float l2 = lx * lx + ly * ly, s2 = sx * sx + sy * sy;
        for (int iz = 0; iz < nz; ++iz) {
          const float dl = zs[iz] - lz, ds = zs[iz] - sz;
          const float d = std::sqrt(l2 + dl * dl) + std::sqrt(s2 + ds * ds);
          const float pos = d * inv_dp - off;
          const int i0 = static_cast<int>(std::floor(pos));
          if (i0 < 0 || i0 + 1 >= bins) continue;
          const float f = pos - i0;
          acc[iz] += h[i0] + f * (h[i0 + 1] - h[i0]);
        }
      }
      store(ix, iy, acc);
      columns.Add();
    }
}

}  // namespace umbra::recon
