#include "tests/recon/concealed_capture.h"

#include <cmath>

#include "core/units.h"
#include "sim/path_tracer.h"
#include "sim/photon_sampler.h"
#include "sim/scenes.h"
#include "sim/transient_renderer.h"

namespace umbra::testing {

Result<ConcealedCapture> MakeConcealedCapture(const ConcealedCase& c) {
  ConcealedCapture out;
  sim::SceneOptions so;
  so.depth_m = 0.5;
  so.size_m = 0.5;
  so.tilt_deg = c.tilt_deg;
  so.sphere_subdivisions = c.sphere_subdivisions;
  UMBRA_ASSIGN_OR_RETURN(out.scene, sim::MakeScene(c.scene, so));
  Mesh fine = sim::RefineMesh(out.scene, 0.04);
  if (c.specular > 0.0) fine.material = {BrdfModel::kBlinnPhong, c.specular, c.shininess};

  Capture& cap = out.capture;
  cap.geometry = ScanGeometry::ConfocalGrid({c.grid, c.grid}, 1.0);
  cap.time = TimeAxis{c.bins, PicosecondsToSeconds(c.bin_width_ps), MetresToSeconds(0.8), false};
  cap.histograms.assign(static_cast<size_t>(cap.num_measurements()) * c.bins, 0.0f);
  const ScanGeometry nominal_geometry = cap.geometry;
  for (auto* points : {&cap.geometry.laser_points, &cap.geometry.sensor_points})
    for (Eigen::Vector3d& p : *points) p += Eigen::Vector3d(c.wall_shift_x_m, c.wall_shift_y_m, 0.0);
  if (c.render_geometry) c.render_geometry(&cap.geometry);
  if (c.path_traced_bounces > 0) {
    sim::PathTracerOptions po;
    po.max_bounces = c.path_traced_bounces;
    po.samples_per_laser_point = 1 << 18;
    po.seed = c.seed;
    UMBRA_RETURN_IF_ERROR(sim::PathTraceTransients(fine, po, &cap));
  } else {
    UMBRA_RETURN_IF_ERROR(sim::RenderTransients(fine, sim::RenderOptions{}, &cap));
  }
  cap.geometry = nominal_geometry;
  double total = 0.0;
  for (float v : cap.histograms) total += v;
  const double scale = c.photons_per_point * cap.num_measurements() / total;

  SensorModel nominal;                      // 25.5 ps sigma Gaussian IRF, 40.9 Hz dark counts
  nominal.laser_repetition_rate_hz = 40e6;  // a 25 ns period keeps the afterpulse and pile-up sums short
  nominal.exposure_s = 2.5e-3;              // 1e5 pulses
  nominal.background_counts_per_bin = 0.5;
  SensorModel truth = nominal;
  truth.irf.sigma_ps = std::hypot(nominal.irf.sigma_ps, c.extra_sigma_ps);
  if (c.extra_tail_ps > 0.0) {
    truth.irf.model = IrfModel::kEmg;
    truth.irf.tau_ps = c.extra_tail_ps;
  }
  if (c.box_ps > 0.0) {
    // The Gaussian on a 1 ps grid, summed over the box (a table IRF).
    double start = 0.0;
    const std::vector<double> g = truth.irf.Discretise(1.0, &start);
    const int w = static_cast<int>(std::lround(c.box_ps));
    truth.irf.model = IrfModel::kTable;
    truth.irf.table.assign(g.size() + w - 1, 0.0);
    for (size_t i = 0; i < g.size(); ++i)
      for (int k = 0; k < w; ++k) truth.irf.table[i + k] += g[i] / w;
    truth.irf.table_start_ps = start - 0.5 * w;
    truth.irf.table_step_ps = 1.0;
  }
  truth.background_counts_per_bin += c.extra_background;
  truth.afterpulsing_probability = c.afterpulsing_probability;
  truth.afterpulsing_tau_ns = c.afterpulsing_tau_ns;
  truth.dead_time_ns = c.dead_time_ns;
  const int nm = cap.num_measurements();
  std::vector<int> step_of(nm);  // place of each measurement (x-major index x * grid + y) in the scan
  for (int m = 0; m < nm; ++m) step_of[m] = m;
  if (c.serpentine_order) {
    for (int y = 0, k = 0; y < c.grid; ++y)
      for (int i = 0; i < c.grid; ++i, ++k) {
        const int x = y % 2 == 0 ? i : c.grid - 1 - i;
        step_of[x * c.grid + y] = k;
        cap.acquisition_order.push_back(x * c.grid + y);
      }
  }

  const auto pulses =
      static_cast<std::int64_t>(std::llround(nominal.laser_repetition_rate_hz * nominal.exposure_s));
  cap.raw_counts.assign(cap.histograms.size(), 0);
  for (int m = 0; m < nm; ++m) {
    std::vector<double> per_pulse(c.bins);
    for (int b = 0; b < c.bins; ++b) per_pulse[b] = scale * cap.histogram(m)[b] / static_cast<double>(pulses);
    // SampleHistogram samples measurement 0 of its model: this point's gain and offset go there.
    SensorModel point = truth;
    point.time_offset_ps = {c.time_offset_ps + (m % c.grid % 2 == 1 ? 0.5 : -0.5) * c.row_alternation_ps +
                            (c.row_offsets_ps.empty() ? 0.0 : c.row_offsets_ps[m % c.grid])};
    point.gain = {1.0 + c.gain_drift * (static_cast<double>(step_of[m]) / (nm - 1) - 0.5)};
    if (c.point_truth) c.point_truth(m, &point);
    sim::PhotonSamplerOptions po;
    po.seed = c.seed * 1000003 + static_cast<std::uint64_t>(m);
    UMBRA_ASSIGN_OR_RETURN(const std::vector<double> h,
                           sim::SampleHistogram(per_pulse, cap.time, point, pulses, po));
    for (int b = 0; b < c.bins; ++b)
      cap.raw_counts[static_cast<size_t>(m) * c.bins + b] = static_cast<std::uint32_t>(h[b]);
  }
  cap.HistogramsFromRawCounts();
  cap.sensor_model = nominal;
  return out;
}

}  // namespace umbra::testing
