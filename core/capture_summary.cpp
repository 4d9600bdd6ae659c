#include "core/capture_summary.h"

#include <algorithm>
#include <limits>
#include <numeric>

#include "core/units.h"

namespace umbra {

namespace {

nlohmann::json Extent(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (points.empty()) return nullptr;
  return {{"x", {lo.x(), hi.x()}}, {"y", {lo.y(), hi.y()}}, {"z", {lo.z(), hi.z()}}};
}

std::string DescribeOrder(const Capture& c) {
  if (c.acquisition_order.empty()) return "index";
  const auto n = static_cast<std::int32_t>(c.acquisition_order.size());
  bool identity = true;
  for (std::int32_t k = 0; k < n && identity; ++k) identity = c.acquisition_order[k] == k;
  if (identity) return "index";
  if (c.provenance.contains("order") && c.provenance["order"].is_string())
    return c.provenance["order"].get<std::string>();
  return "custom";
}

}  // namespace

nlohmann::json SummarizeCapture(const Capture& c) {
  const ScanGeometry& g = c.geometry;
  const int bins = c.time.bins;
  // Counts per bin summed over every measurement.
  std::vector<double> per_bin(static_cast<size_t>(std::max(bins, 0)), 0.0);
  double total = 0;
  const int m_count = c.num_measurements();
  for (int m = 0; m < m_count; ++m)
    for (int t = 0; t < bins; ++t) {
      const size_t i = static_cast<size_t>(m) * bins + t;
      const double v = c.has_raw_counts() ? static_cast<double>(c.raw_counts[i]) : c.histograms[i];
      per_bin[t] += v;
      total += v;
    }
  const int peak = per_bin.empty()
                       ? -1
                       : static_cast<int>(std::max_element(per_bin.begin(), per_bin.end()) - per_bin.begin());
  nlohmann::json aux = nlohmann::json::object();
  for (const auto& [name, a] : c.auxiliary) aux[name] = a.shape;
  nlohmann::json j = {
      {"layout", ScanLayoutName(g.layout)},
      {"confocal", g.is_confocal()},
      {"laser_grid", {g.laser_grid.nx, g.laser_grid.ny}},
      {"sensor_grid", {g.sensor_grid.nx, g.sensor_grid.ny}},
      {"laser_points", g.laser_points.size()},
      {"sensor_points", g.sensor_points.size()},
      {"measurements", m_count},
      {"bins", bins},
      {"bin_width_ps", SecondsToPicoseconds(c.time.bin_width_s)},
      {"t_start_ps", SecondsToPicoseconds(c.time.start_s)},
      {"path_start_m", c.time.path_start_m()},
      {"includes_wall_legs", c.time.includes_wall_legs},
      {"raw_counts", c.has_raw_counts()},
      {c.has_raw_counts() ? "total_counts" : "total_intensity", total},
      {"peak_bin", peak},
      {"peak_bin_time_ps", peak >= 0 ? SecondsToPicoseconds(c.time.bin_centre_s(peak)) : 0.0},
      {"wall_extent_m", Extent(g.sensor_points)},
      {"laser_extent_m", Extent(g.laser_points)},
      {"sensor_model", c.sensor_model.has_value()},
      {"acquisition_order", DescribeOrder(c)},
      {"auxiliary", aux},
      {"provenance", c.provenance},
  };
  return j;
}

}  // namespace umbra
