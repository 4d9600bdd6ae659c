// A blob's region in the data: the bins its light can reach. For every measurement, the optical paths
// laser point -> blob -> sensor point within [-4, +2] sigma of the path through its centre (the front of
// the level set lies in front of the centre). Used to attribute residuals (blob_split.h) and counts (the
// per-blob albedo's start) to blobs.
#pragma once

#include <algorithm>
#include <cmath>

#include "core/capture.h"
#include "core/wall_legs.h"
#include "recon/synthesis/blob_field.h"

namespace umbra::recon::synthesis {

// Calls fn(i) for the index i (the capture's histogram layout) of every bin in the region of `blob`.
template <typename Fn>
void ForEachBinOfBlob(const Capture& capture, const Blob& blob, Fn&& fn) {
  const ScanGeometry& g = capture.geometry;
  const TimeAxis& t = capture.time;
  for (int m = 0; m < capture.num_measurements(); ++m) {
    const MeasurementPair p = g.pair(m);
    const double path = (g.laser_points[p.laser] - blob.centre).norm() +
                        (blob.centre - g.sensor_points[p.sensor]).norm() + WallLegsInTime(g, t, m);
    const int lo = std::max(0, static_cast<int>(std::floor(t.FractionalBinOfPath(path - 4 * blob.sigma))));
    const int hi =
        std::min(t.bins - 1, static_cast<int>(std::floor(t.FractionalBinOfPath(path + 2 * blob.sigma))));
    for (int k = lo; k <= hi; ++k) fn(static_cast<size_t>(m) * t.bins + k);
  }
}

}  // namespace umbra::recon::synthesis
