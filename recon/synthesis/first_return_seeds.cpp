#include "recon/synthesis/first_return_seeds.h"
#include "core/median.h"
#include "core/wall_legs.h"

#include <algorithm>
#include <cmath>

namespace umbra::recon::synthesis {

std::vector<FirstReturnSeed> FirstReturnSeeds(const Capture& capture) {
  std::vector<FirstReturnSeed> seeds;
  if (capture.histograms.empty()) return seeds;
  // Background: the median bin (signal fills a few bins of each histogram).
  const double background = std::max(0.0f, Median(capture.histograms));
  const ScanGeometry& g = capture.geometry;
  const TimeAxis& t = capture.time;
  for (int m = 0; m < capture.num_measurements(); ++m) {
    const auto h = capture.histogram(m);
    const int bins = t.bins;
    int peak = 0;
    double signal = 0;
    for (int b = 0; b < bins; ++b) {
      if (h[b] > h[peak]) peak = b;
      signal += std::max(0.0, h[b] - background);
    }
    const double height = h[peak] - background;
    if (!(height > 5.0 * std::sqrt(background + 1.0))) continue;
    int first = peak;
    while (first > 0 && h[first - 1] - background > 0.25 * height) --first;
    const MeasurementPair p = g.pair(m);
    const Eigen::Vector3d& l = g.laser_points[p.laser];
    const Eigen::Vector3d& s = g.sensor_points[p.sensor];
    const double legs = WallLegsInTime(g, t, m);
    const double r = t.bin_centre_m(first) - legs;
    const double half_baseline = 0.5 * (l - s).norm();
    if (!(0.5 * r > half_baseline)) continue;
    const double d = std::sqrt(0.25 * r * r - half_baseline * half_baseline);
    seeds.push_back({0.5 * (l + s) + d * Eigen::Vector3d::UnitZ(), signal});
  }
  return seeds;
}

}  // namespace umbra::recon::synthesis
