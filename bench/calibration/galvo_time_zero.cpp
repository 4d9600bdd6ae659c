// Per-point time zeros of `umbra calibrate --kind timing` on the galvo capture against the lab's own:
// the direct-return bins of its calibration scans (peak1.mat, peak2.mat; its recipe shifts each histogram by
// their mean). Prints the mean and RMS difference of the wall-return times.
//   galvo_time_zero ../shared/data/galvo-nonconfocal cal.json
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/capture_io.h"
#include "core/json_io.h"
#include "core/units.h"

int main(int argc, char** argv) {
  using namespace umbra;
  if (argc != 3) return std::fprintf(stderr, "usage: galvo_time_zero GALVO_FOLDER CAL.json\n"), 2;
  auto c = ReadCapture(argv[1]);
  auto cal = ReadJsonFile(argv[2]);
  if (!c.ok() || !cal.ok() || !cal->contains("time_zero_ps"))
    return std::fprintf(stderr, "cannot read the capture or the timing calibration\n"), 1;
  const std::vector<double> zero = (*cal)["time_zero_ps"].get<std::vector<double>>();
  const auto& p1 = c->auxiliary.at("peak1_bin").values;
  const auto& p2 = c->auxiliary.at("peak2_bin").values;
  const int n = c->num_measurements();
  if (static_cast<int>(zero.size()) != n) return std::fprintf(stderr, "time zeros do not match\n"), 1;
  const double bin_ps = SecondsToPicoseconds(c->time.bin_width_s);
  const double start_ps = SecondsToPicoseconds(c->time.start_s);
  double mean = 0, square = 0, mean_own = 0, square_own = 0;
  std::vector<double> diff(n), own(n);
  for (int m = 0; m < n; ++m) {
    const MeasurementPair p = c->geometry.pair(m);
    const double legs_ps = SecondsToPicoseconds(
        MetresToSeconds((c->geometry.laser_points[p.laser] - c->geometry.laser_origin).norm() +
                        (c->geometry.sensor_points[p.sensor] - c->geometry.sensor_origin).norm()));
    const double ours = zero[m] + legs_ps;                                 // fitted centre, capture time
    const double lab = start_ps + (0.5 * (p1[m] + p2[m]) + 0.5) * bin_ps;  // their peak bins' centre
    diff[m] = ours - lab;
    mean += diff[m] / n;
    // The capture's own maximum bin (its direct return's peak).
    const auto h = c->histogram(m);
    const int peak = static_cast<int>(std::max_element(h.begin(), h.end()) - h.begin());
    own[m] = ours - (start_ps + (peak + 0.5) * bin_ps);
    mean_own += own[m] / n;
  }
  for (double d : diff) square += (d - mean) * (d - mean) / n;
  for (double d : own) square_own += (d - mean_own) * (d - mean_own) / n;
  std::printf(
      "%d points: fitted wall-return time - the capture's own peak bin: mean %.1f ps, rms about the "
      "mean %.1f ps\n",
      n, mean_own, std::sqrt(square_own));
  std::printf(
      "%d points: fitted wall-return time - lab's (peak1 + peak2) / 2: mean %.1f ps (%.2f bins), "
      "rms about the mean %.1f ps (%.2f bins of %.0f ps)\n",
      n, mean, mean / bin_ps, std::sqrt(square), std::sqrt(square) / bin_ps, bin_ps);
  return 0;
}
