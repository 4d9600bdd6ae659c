#include "recon/time_profile.h"

#include <algorithm>
#include <cmath>

namespace umbra::recon {

Status TimeProfileOptions::Validate() const {
  if (!(direct_search_m >= 0)) return InvalidArgumentError("direct_search_m: must be >= 0");
  if (!(box_m > 0)) return InvalidArgumentError("box_m: must be > 0");
  if (!(direct_sigmas > 0) || !(signal_sigmas > 0)) return InvalidArgumentError("sigmas: must be > 0");
  if (!(signal_fraction >= 0 && signal_fraction < 1))
    return InvalidArgumentError("signal_fraction: expected a fraction in [0, 1)");
  return Status::Ok();
}

namespace {

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * v.size()));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

int ArgMax(const double* v, int lo, int hi) {
  int best = lo;
  for (int i = lo + 1; i < hi; ++i)
    if (v[i] > v[best]) best = i;
  return best;
}

}  // namespace

TimeProfile AnalyzeTimeProfile(const ScanGeometry& geometry, const TimeAxis& time,
                               const std::vector<float>& histograms, const TimeProfileOptions& options,
                               int gate_end_bin) {
  TimeProfile p;
  p.depth_margin_m = options.box_m;
  const int n = geometry.num_measurements(), nb = time.bins;
  if (n <= 0 || nb <= 0 || histograms.size() != static_cast<size_t>(n) * nb) return p;
  const double dp = time.bin_width_m(), p0 = time.path_start_m();
  p.min_pair_distance_m = 1e30;
  for (int m = 0; m < n; ++m) {
    const MeasurementPair pr = geometry.pair(m);
    const double d = (geometry.laser_points[pr.laser] - geometry.sensor_points[pr.sensor]).norm();
    p.min_pair_distance_m = std::min(p.min_pair_distance_m, d);
    p.max_pair_distance_m = std::max(p.max_pair_distance_m, d);
  }

  // Aggregate histogram, summed in boxes of about box_m of path.
  std::vector<double> h(nb, 0.0);
  for (int m = 0; m < n; ++m) {
    const float* hm = histograms.data() + static_cast<size_t>(m) * nb;
    for (int t = 0; t < nb; ++t) h[t] += hm[t];
  }
  const int box = std::clamp(static_cast<int>(std::lround(options.box_m / dp)), 1, nb);
  const int nbox = nb / box;
  std::vector<double> s(nbox, 0.0);
  for (int i = 0; i < nbox; ++i)
    for (int t = i * box; t < (i + 1) * box; ++t) s[i] += h[t];
  p.box_bins = box;
  // Floor: a low quantile of the boxes. Noise: the spread of bin-to-bin differences of single measurements
  // in the quietest boxes (var(h[t+1] - h[t]) = 2 sigma^2 for independent bins; also right for sparse
  // Poisson counts, where a median absolute deviation would be 0); a box of the aggregate then has
  // sigma sqrt(n box).
  const double floor_box = Quantile(s, 0.1);
  const double quiet = Quantile(s, 0.2);
  double d2 = 0, count = 0;
  for (int i = 0; i < nbox; ++i) {
    if (s[i] > quiet) continue;
    for (int m = 0; m < n; ++m) {
      const float* hm = histograms.data() + static_cast<size_t>(m) * nb;
      for (int t = i * box; t + 1 < (i + 1) * box; ++t) d2 += (hm[t + 1] - hm[t]) * (hm[t + 1] - hm[t]);
    }
    count += static_cast<double>(n) * (box - 1);
  }
  p.noise_per_bin = count > 0 ? std::sqrt(0.5 * d2 / count) : 0.0;
  const double sigma_box = p.noise_per_bin * std::sqrt(static_cast<double>(n) * box);
  p.floor_per_bin = floor_box / box;
  auto excess = [&](int i) { return s[i] - floor_box; };

  // Direct return: the brightest box up to the search path, then its last box above a quarter of it (the
  // laser spot and the detection spot may give two peaks), then the IRF tail while it still falls.
  int end = 0;
  if (gate_end_bin >= 0) {
    end = std::min(gate_end_bin, nb);
  } else if (nbox > 0) {
    const double search_end = p.max_pair_distance_m + options.direct_search_m;
    int window = 1;
    while (window < nbox && p0 + window * box * dp < search_end) ++window;
    const int peak = ArgMax(s.data(), 0, window);
    if (excess(peak) > options.direct_sigmas * sigma_box && excess(peak) > 0) {
      int last = peak;
      for (int i = peak; i < window; ++i)
        if (excess(i) > 0.25 * excess(peak)) last = i;
      int i = last;
      while (i + 1 < nbox && s[i + 1] < s[i] && excess(i + 1) > 3.0 * sigma_box) ++i;
      end = std::min(nb, (i + 1) * box);
      p.direct_found = true;
      p.direct_peak_bin = ArgMax(h.data(), peak * box, (peak + 1) * box);
      // Each measurement's own peak in the search window moves its gate by up to a box.
      p.gate_end_bins.resize(n);
      const int window_bins = window * box;
      for (int m = 0; m < n; ++m) {
        const float* hm = histograms.data() + static_cast<size_t>(m) * nb;
        const int own = static_cast<int>(std::max_element(hm, hm + window_bins) - hm);
        const int shift = hm[own] > 0 ? std::clamp(own - p.direct_peak_bin, -box, box) : 0;
        p.gate_end_bins[m] = std::clamp(end + shift, 0, nb);
      }
    }
  }
  p.gate_end_bin = end;

  // Signal: the boxes after the gate that stand clearly above the floor.
  const int first_box = (end + box - 1) / box;
  if (first_box < nbox) {
    const int peak = ArgMax(s.data(), first_box, nbox);
    if (excess(peak) > options.signal_sigmas * sigma_box && excess(peak) > 0) {
      const double level =
          std::max(options.signal_sigmas * sigma_box, options.signal_fraction * excess(peak));
      int first = peak, last = peak;
      for (int i = first_box; i < nbox; ++i)
        if (excess(i) > level) {
          first = std::min(first, i);
          last = i;
        }
      double sum = 0;
      for (int i = first; i <= last; ++i) sum += std::max(0.0, excess(i));
      p.signal_found = true;
      p.signal_first_bin = first * box;
      p.signal_last_bin = (last + 1) * box - 1;
      p.signal_peak_bin = ArgMax(h.data(), peak * box, (peak + 1) * box);
      p.signal_per_bin = sum / (static_cast<double>(n) * box * (last - first + 1));
    }
  }
  return p;
}

bool TimeProfile::DepthRange(const TimeAxis& time, double* z0, double* z1) const {
  if (!signal_found) return false;
  const double dp = time.bin_width_m(), p0 = time.path_start_m();
  const double first = p0 + signal_first_bin * dp, last = p0 + (signal_last_bin + 1) * dp;
  const double d = max_pair_distance_m;
  *z0 = std::max(0.0, 0.5 * std::sqrt(std::max(0.0, first * first - d * d)) - depth_margin_m);
  *z1 = std::max(*z0 + depth_margin_m, 0.5 * last + depth_margin_m);
  return true;
}

nlohmann::json TimeProfile::ToJson(const TimeAxis& time) const {
  const double dp = time.bin_width_m(), p0 = time.path_start_m();
  auto path = [&](double bin) { return p0 + bin * dp; };
  nlohmann::json direct = {
      {"found", direct_found}, {"gate_end_bin", gate_end_bin}, {"gate_end_path_m", path(gate_end_bin)}};
  if (direct_found) {
    direct["peak_bin"] = direct_peak_bin;
    direct["peak_path_m"] = path(direct_peak_bin + 0.5);
    std::vector<int> e = gate_end_bins;
    std::sort(e.begin(), e.end());
    if (!e.empty()) direct["gate_end_bins_per_measurement"] = {e.front(), e[e.size() / 2], e.back()};
  }
  nlohmann::json signal = {{"found", signal_found}};
  if (signal_found) {
    double z0 = 0, z1 = 0;
    DepthRange(time, &z0, &z1);
    signal["bins"] = {signal_first_bin, signal_last_bin};
    signal["peak_bin"] = signal_peak_bin;
    signal["path_m"] = {path(signal_first_bin), path(signal_last_bin + 1)};
    signal["peak_path_m"] = path(signal_peak_bin + 0.5);
    signal["peak_depth_m"] = 0.5 * path(signal_peak_bin + 0.5);
    signal["depth_window_m"] = {z0, z1};
    signal["mean_excess_per_bin"] = signal_per_bin;
  }
  return {{"box_bins", box_bins},           {"floor_per_bin", floor_per_bin},
          {"noise_per_bin", noise_per_bin}, {"pair_distance_m", {min_pair_distance_m, max_pair_distance_m}},
          {"direct_return", direct},        {"signal", signal}};
}

}  // namespace umbra::recon
