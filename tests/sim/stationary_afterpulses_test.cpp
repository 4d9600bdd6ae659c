// The stationary detections with afterpulses (StationaryDetectionWithAfterpulses): the march that jumps
// over the geometric tail of its slow convergence gives what the plain lap-by-lap march gives, run to a
// tighter tolerance, in far fewer laps where the afterpulse delay spans many laser periods.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/sensor_response.h"

namespace umbra::sim {
namespace {

struct MarchCase {
  double peak;  // photons per pulse in the peak
  int dead_bins;
  double p, tau_bins;
};

// A 25 ns period of 16 ps bins (the diagnosis tests' set-up): a Gaussian peak on a faint background.
std::vector<double> Photons(double peak) {
  std::vector<double> photons(1562, 1e-6);
  for (size_t b = 0; b < photons.size(); ++b)
    photons[b] += peak * std::exp(-0.5 * std::pow((b - 400.0) / 3.0, 2)) / 7.52;
  return photons;
}

TEST(StationaryAfterpulses, ExtrapolatedMarchEqualsTheLongMarch) {
  const MarchCase cases[] = {
      {0.5, 125, 0.05, 1000.0 / 0.016},   // 2 ns dead time, 1 us afterpulse delay: 0.975 per lap
      {0.5, 125, 0.3, 300.0 / 0.016},     // strong afterpulsing, 300 ns
      {0.5, 1000, 0.01, 1000.0 / 0.016},  // dead time of most of the period
      {0.5, 2000, 0.05, 1000.0 / 0.016},  // dead time longer than the period
      {5.0, 125, 0.9, 1000.0 / 0.016},    // near saturation: the peak holds 5 photons per pulse
      {5.0, 1000, 0.3, 300.0 / 0.016},
      {0.5, 125, 0.05, 1.0 / 0.016},  // a short delay: converges in a few laps either way
  };
  for (const MarchCase& c : cases) {
    const std::vector<double> photons = Photons(c.peak);
    const StationaryDetections fast =
        StationaryDetectionWithAfterpulses(photons, c.dead_bins, c.dead_bins, c.p, c.tau_bins);
    StationaryMarch lap_by_lap;
    lap_by_lap.extrapolate = false;
    lap_by_lap.tolerance = 1e-13;
    lap_by_lap.absolute_tolerance = 1e-17;
    lap_by_lap.max_laps = 100000;
    const StationaryDetections reference =
        StationaryDetectionWithAfterpulses(photons, c.dead_bins, c.dead_bins, c.p, c.tau_bins, lap_by_lap);
    ASSERT_LT(reference.laps, lap_by_lap.max_laps) << "the reference must converge";
    // Relative to the value, or to 0.01 detections per pulse for fainter bins (the march's own absolute
    // tolerance is 1e-13 per pulse).
    double worst = 0.0;
    for (size_t b = 0; b < photons.size(); ++b) {
      worst = std::max(worst, std::abs(fast.total[b] - reference.total[b]) / (reference.total[b] + 1e-2));
      worst = std::max(worst, std::abs(fast.afterpulses[b] - reference.afterpulses[b]) /
                                  (reference.afterpulses[b] + 1e-2));
    }
    const std::string name = "peak " + std::to_string(c.peak) + " dead " + std::to_string(c.dead_bins) +
                             " p " + std::to_string(c.p) + " tau " + std::to_string(c.tau_bins);
    EXPECT_LT(worst, 1e-9) << name;
    EXPECT_LE(fast.laps, reference.laps) << name;
    if (c.tau_bins * 0.016 >= 300.0) {  // slow: at least 0.92 per lap
      EXPECT_LT(fast.laps * 5, reference.laps)
          << name << ": " << fast.laps << " laps, lap by lap " << reference.laps;
    }
  }
}

}  // namespace
}  // namespace umbra::sim
