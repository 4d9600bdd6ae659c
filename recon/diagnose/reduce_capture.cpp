#include "recon/diagnose/reduce_capture.h"

#include <fmt/format.h>

namespace umbra::recon::diagnose {

Status ReduceOptions::Validate() const {
  if (point_step < 1 || time_downsample < 1 || first_bin < 0)
    return InvalidArgumentError("diagnose: point step and time downsampling must be >= 1, first bin >= 0");
  return Status::Ok();
}

Result<Capture> ReduceCapture(const Capture& c, const ReduceOptions& o) {
  UMBRA_RETURN_IF_ERROR(o.Validate());
  if (o.identity()) return c;
  const GridSize g = c.geometry.sensor_grid;
  // Grids of one measurement per point: confocal, or (laser_i, sensor_i) pairs on a grid (a galvo scan).
  const ScanLayout layout = c.geometry.layout;
  const bool point_grid = (layout == ScanLayout::kConfocalGrid || layout == ScanLayout::kPairList) &&
                          g.count() == c.num_measurements() && c.geometry.laser_grid == g;
  if (o.point_step > 1 && !point_grid)
    return InvalidArgumentError(
        "diagnose: a point step needs a grid with one measurement per point (confocal or laser/sensor "
        "pairs)");
  const int bins = (c.time.bins - o.first_bin) / o.time_downsample;
  if (bins < 1) return InvalidArgumentError(fmt::format("diagnose: no bins left after bin {}", o.first_bin));

  Capture r;
  std::vector<int> kept;  // input measurement of each output measurement
  if (o.point_step > 1) {
    const int nx = g.nx / o.point_step, ny = g.ny / o.point_step;
    if (nx < 1 || ny < 1) return InvalidArgumentError("diagnose: the point step leaves no grid points");
    r.geometry = c.geometry;
    r.geometry.laser_grid = r.geometry.sensor_grid = {nx, ny};
    for (auto* v : {&r.geometry.laser_points, &r.geometry.laser_normals, &r.geometry.sensor_points,
                    &r.geometry.sensor_normals})
      v->clear();
    for (int ix = 0; ix < nx; ++ix)
      for (int iy = 0; iy < ny; ++iy) {
        const int m = (ix * o.point_step + o.point_step / 2) * g.ny + iy * o.point_step + o.point_step / 2;
        kept.push_back(m);
        r.geometry.laser_points.push_back(c.geometry.laser_points[m]);
        r.geometry.laser_normals.push_back(c.geometry.laser_normals[m]);
        r.geometry.sensor_points.push_back(c.geometry.sensor_points[m]);
        r.geometry.sensor_normals.push_back(c.geometry.sensor_normals[m]);
      }
    // The kept points in the order they were acquired.
    if (c.acquisition_order.size() == static_cast<size_t>(c.num_measurements())) {
      std::vector<int> output_of(c.num_measurements(), -1);
      for (size_t k = 0; k < kept.size(); ++k) output_of[kept[k]] = static_cast<int>(k);
      for (int m : c.acquisition_order)
        if (output_of[m] >= 0) r.acquisition_order.push_back(output_of[m]);
    }
  } else {
    r.geometry = c.geometry;
    for (int m = 0; m < c.num_measurements(); ++m) kept.push_back(m);
    r.acquisition_order = c.acquisition_order;
  }
  r.time = c.time;
  r.time.bins = bins;
  r.time.start_s = c.time.start_s + o.first_bin * c.time.bin_width_s;
  r.time.bin_width_s = c.time.bin_width_s * o.time_downsample;
  const size_t n_in = c.time.bins, n_out = bins;
  r.histograms.assign(kept.size() * n_out, 0.0f);
  if (c.has_raw_counts()) r.raw_counts.assign(kept.size() * n_out, 0);
  for (size_t k = 0; k < kept.size(); ++k)
    for (size_t b = 0; b < n_out; ++b)
      for (int j = 0; j < o.time_downsample; ++j) {
        const size_t in = kept[k] * n_in + o.first_bin + b * o.time_downsample + j;
        r.histograms[k * n_out + b] += c.histograms[in];
        if (c.has_raw_counts()) r.raw_counts[k * n_out + b] += c.raw_counts[in];
      }
  r.sensor_model = c.sensor_model;
  if (r.sensor_model) {
    auto pick = [&](std::vector<double>& v) {
      if (v.empty()) return;
      std::vector<double> out;
      for (int m : kept) out.push_back(v[m]);
      v = std::move(out);
    };
    pick(r.sensor_model->gain);
    pick(r.sensor_model->time_offset_ps);
  }
  r.scene_info = c.scene_info;
  r.provenance = c.provenance;
  r.provenance["diagnose_reduction"] = {
      {"point_step", o.point_step}, {"time_downsample", o.time_downsample}, {"first_bin", o.first_bin}};
  UMBRA_RETURN_IF_ERROR(r.Validate());
  return r;
}

}  // namespace umbra::recon::diagnose
