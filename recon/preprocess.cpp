#include "recon/preprocess.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim/sensor_response.h"

namespace umbra::recon {

void CoatesCorrect(const SensorModel& model, const TimeAxis& time, float* h) {
  std::vector<double> counts(h, h + time.bins);
  sim::InvertPileUp(model, time, counts);
  for (int i = 0; i < time.bins; ++i) h[i] = static_cast<float>(counts[i]);
}

void ShiftHistogram(const float* in, int bins, double shift_bins, float* out) {
  const double fl = std::floor(shift_bins);
  const int whole = static_cast<int>(fl);
  const float frac = static_cast<float>(shift_bins - fl);
  // out[i] = in(i - shift) = (1 - frac) in[i - whole] + frac in[i - whole - 1]
  for (int i = 0; i < bins; ++i) {
    const int a = i - whole, b = i - whole - 1;
    const float va = (a >= 0 && a < bins) ? in[a] : 0.0f;
    const float vb = (b >= 0 && b < bins) ? in[b] : 0.0f;
    out[i] = (1.0f - frac) * va + frac * vb;
  }
}

Result<PreparedCapture> Prepare(const Capture& capture, const ReconOptions& options) {
  UMBRA_RETURN_IF_ERROR(options.Validate());
  UMBRA_RETURN_IF_ERROR(capture.Validate());
  PreparedCapture p;
  p.geometry = capture.geometry;
  p.time = capture.time;
  const int n = capture.num_measurements();
  const int bins = capture.time.bins;
  if (!capture.histograms.empty()) {
    p.histograms = capture.histograms;
  } else if (capture.has_raw_counts()) {
    p.histograms.assign(capture.raw_counts.begin(), capture.raw_counts.end());
  } else {
    return InvalidArgumentError("capture holds no histograms");
  }
  if (p.histograms.size() != static_cast<size_t>(n) * bins)
    return InvalidArgumentError(fmt::format("capture: {} histogram values for {} measurements x {} bins",
                                            p.histograms.size(), n, bins));
  std::vector<float> tmp(bins);

  // Sensor model: undo what the detector did, in the reverse order of DESIGN.md section 2.
  nlohmann::json sensor = {{"present", capture.sensor_model.has_value()}, {"applied", false}};
  if (capture.sensor_model && options.use_sensor_model) {
    const SensorModel& sm = *capture.sensor_model;
    sensor["applied"] = true;
    const double pulses = sm.laser_repetition_rate_hz * sm.exposure_s;
    const bool pile_up = sm.dead_time_ns > 0.0 && pulses > 0.0;
    const double background = sm.background_counts_per_bin + sm.DarkCountsPerBin(capture.time.bin_width_s);
    const bool gains = !sm.gain.empty() && sm.gain.size() == static_cast<size_t>(n);
    const bool offsets = !sm.time_offset_ps.empty() && sm.time_offset_ps.size() == static_cast<size_t>(n);
    const double bin_ps = SecondsToPicoseconds(capture.time.bin_width_s);
#pragma omp parallel for schedule(static) firstprivate(tmp)
    for (int m = 0; m < n; ++m) {
      float* h = p.histograms.data() + static_cast<size_t>(m) * bins;
      if (pile_up) CoatesCorrect(sm, capture.time, h);
      for (int t = 0; t < bins; ++t) h[t] -= static_cast<float>(background);
      if (gains && sm.gain[m] > 0) {
        const float g = static_cast<float>(1.0 / sm.gain[m]);
        for (int t = 0; t < bins; ++t) h[t] *= g;
      }
      if (offsets && sm.time_offset_ps[m] != 0.0) {
        ShiftHistogram(h, bins, -sm.time_offset_ps[m] / bin_ps, tmp.data());
        std::copy(tmp.begin(), tmp.end(), h);
      }
    }
    sensor["pile_up_coates"] = pile_up;
    if (pile_up) sensor["pulses_per_point"] = pulses;
    sensor["background_subtracted_per_bin"] = background;
    sensor["gain_corrected"] = gains;
    sensor["time_offsets_corrected"] = offsets;
  }
  p.used["sensor_model"] = sensor;

  // Wall legs: bring every histogram to t = 0 at the wall. The axis start moves by the shortest legs and
  // each histogram shifts earlier by its legs beyond that, so nothing of the hidden scene is cut off.
  p.used["wall_legs_removed"] = capture.time.includes_wall_legs;
  if (capture.time.includes_wall_legs) {
    const double dp = capture.time.bin_width_m();
    std::vector<double> legs(n);
    for (int m = 0; m < n; ++m) legs[m] = capture.geometry.WallLegsLength(m);
    const double min_legs = *std::min_element(legs.begin(), legs.end());
#pragma omp parallel for schedule(static) firstprivate(tmp)
    for (int m = 0; m < n; ++m) {
      float* h = p.histograms.data() + static_cast<size_t>(m) * bins;
      ShiftHistogram(h, bins, -(legs[m] - min_legs) / dp, tmp.data());
      std::copy(tmp.begin(), tmp.end(), h);
    }
    p.time.start_s -= MetresToSeconds(min_legs);
    p.time.includes_wall_legs = false;
    p.used["wall_legs_m"] = {min_legs, *std::max_element(legs.begin(), legs.end())};
  }

  // Temporal downsampling: sum groups of `downsample` bins.
  const int ds = options.downsample;
  if (ds > 1) {
    const int out_bins = bins / ds;
    if (out_bins < 2)
      return InvalidArgumentError(fmt::format("downsample {}: only {} bins in the capture", ds, bins));
    std::vector<float> down(static_cast<size_t>(n) * out_bins, 0.0f);
#pragma omp parallel for schedule(static)
    for (int m = 0; m < n; ++m)
      for (int t = 0; t < out_bins * ds; ++t)
        down[static_cast<size_t>(m) * out_bins + t / ds] += p.histograms[static_cast<size_t>(m) * bins + t];
    p.histograms = std::move(down);
    p.time.bins = out_bins;
    p.time.bin_width_s *= ds;
  }
  p.used["downsample"] = ds;

  // Gate: drop the direct return of the wall and everything closer than gate_m of optical path; without
  // gate_m, the direct return and its IRF tail as found in the data (auto gate).
  const int nb = p.time.bins;
  int manual = -1;
  if (options.gate_m > 0) {
    manual = 0;
    while (manual < nb &&
           p.time.path_start_m() + (manual + 1) * p.time.bin_width_m() <= options.gate_m + 1e-9)
      ++manual;
  } else if (!options.auto_gate) {
    manual = 0;
  }
  p.profile = AnalyzeTimeProfile(p.geometry, p.time, p.histograms, TimeProfileOptions{}, manual);
  const bool automatic = manual < 0 && p.profile.direct_found;
  for (int m = 0; m < n; ++m) {
    const int end = automatic ? p.profile.gate_end_bins[m] : std::max(manual, 0);
    std::fill_n(p.histograms.data() + static_cast<size_t>(m) * nb, end, 0.0f);
  }
  p.used["gate"] = options.gate_m > 0 ? "manual" : automatic ? "auto" : "none";
  if (options.gate_m > 0) p.used["gate_m"] = options.gate_m;
  if (automatic) p.used["gate_m"] = p.time.path_start_m() + p.profile.gate_end_bin * p.time.bin_width_m();
  p.used["gated_bins"] = p.profile.gate_end_bin;
  p.used["time_profile"] = p.profile.ToJson(p.time);
  p.used["bins"] = p.time.bins;
  p.used["bin_width_ps"] = SecondsToPicoseconds(p.time.bin_width_s);
  p.used["layout"] = ScanLayoutName(capture.geometry.layout);
  p.used["measurements"] = n;
  return p;
}

namespace {

// Regular spacing of a planar grid of points (x-major, index ix * ny + iy), or an error.
Status GridSpacing(const std::vector<Eigen::Vector3d>& pts, GridSize g, double* x0, double* y0, double* dx,
                   double* dy) {
  if (g.nx < 2 || g.ny < 2) return InvalidArgumentError("the scan grid needs at least 2 x 2 points");
  *x0 = pts[0].x();
  *y0 = pts[0].y();
  *dx = pts[g.ny].x() - pts[0].x();
  *dy = pts[1].y() - pts[0].y();
  const double tol = 1e-3 * std::max(std::abs(*dx), std::abs(*dy)) + 1e-9;
  for (int ix = 0; ix < g.nx; ++ix)
    for (int iy = 0; iy < g.ny; ++iy) {
      const Eigen::Vector3d& q = pts[ix * g.ny + iy];
      if (std::abs(q.x() - (*x0 + ix * *dx)) > tol || std::abs(q.y() - (*y0 + iy * *dy)) > tol ||
          std::abs(q.z()) > tol)
        return InvalidArgumentError(
            fmt::format("scan point ({}, {}) is not on a regular planar grid at z = 0", ix, iy));
    }
  if (std::abs(*dx) < 1e-12 || std::abs(*dy) < 1e-12)
    return InvalidArgumentError("scan grid spacing is zero");
  return Status::Ok();
}

// Heights of the wall points above the relay-wall plane z = 0 (DESIGN.md section 1). A point at height h
// (along the normal +z) is closer to the hidden scene than its projection (x, y, 0): light leaving it at
// angle theta from the normal travels h cos(theta) less. The first-order correction subtracts h per leg,
// exact along the normal (the usual treatment of imperfect relay walls in the f-k / phasor-field
// literature); its error h (1 - cos theta) stays under one bin of optical path (the time axis' own
// resolution) for light within 45 degrees of the normal while |h| <= tolerance = bin / (1 - cos 45 deg),
// 3.41 bins.
struct WallHeights {
  double tolerance_m = 0;
  double max_abs_m = 0;
  double rms_m = 0;
  Eigen::Vector3d fit_normal = Eigen::Vector3d::UnitZ();  // least-squares plane, for the report
  double fit_offset_m = 0, fit_rms_m = 0;                 // its z at the centroid and residual
  bool corrected = false;                                 // some point is off z = 0

  double PathChange(const ScanGeometry& g, const MeasurementPair& pr) const {
    return corrected ? g.laser_points[pr.laser].z() + g.sensor_points[pr.sensor].z() : 0.0;
  }
  nlohmann::json ToJson() const {
    return {{"reference_plane", "z = 0"},
            {"corrected_to_first_order", corrected},
            {"max_abs_height_m", max_abs_m},
            {"rms_height_m", rms_m},
            {"tolerance_m", tolerance_m},
            {"fitted_plane_normal", {fit_normal.x(), fit_normal.y(), fit_normal.z()}},
            {"fitted_plane_z_at_centroid_m", fit_offset_m},
            {"fitted_plane_rms_m", fit_rms_m}};
  }
};

Result<WallHeights> MeasureWallHeights(const ScanGeometry& g, double bin_width_m) {
  WallHeights w;
  w.tolerance_m = bin_width_m / (1.0 - std::cos(std::numbers::pi / 4));
  std::vector<Eigen::Vector3d> pts(g.laser_points.begin(), g.laser_points.end());
  pts.insert(pts.end(), g.sensor_points.begin(), g.sensor_points.end());
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double sum2 = 0;
  for (const auto& q : pts) {
    centroid += q;
    w.max_abs_m = std::max(w.max_abs_m, std::abs(q.z()));
    sum2 += q.z() * q.z();
  }
  centroid /= static_cast<double>(pts.size());
  w.rms_m = std::sqrt(sum2 / static_cast<double>(pts.size()));
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& q : pts) cov += (q - centroid) * (q - centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  w.fit_normal = eig.eigenvectors().col(0);  // smallest eigenvalue
  if (w.fit_normal.z() < 0) w.fit_normal = -w.fit_normal;
  w.fit_offset_m = centroid.z();
  w.fit_rms_m = std::sqrt(std::max(0.0, eig.eigenvalues()(0)) / static_cast<double>(pts.size()));
  w.corrected = w.max_abs_m > 0;
  if (w.max_abs_m > w.tolerance_m)
    return InvalidArgumentError(fmt::format(
        "lct and fk need a wall within {:.3f} m of the plane z = 0 (3.41 bins of {:.4f} m: "
        "the first-order height correction's limit); a wall point is {:.3f} m off it (best-fit plane: normal "
        "({:.3f}, {:.3f}, {:.3f}), RMS residual {:.3f} m); use bp, fbp or phasor, which take any wall, or "
        "--downsample for wider bins",
        w.tolerance_m, bin_width_m, w.max_abs_m, w.fit_normal.x(), w.fit_normal.y(), w.fit_normal.z(),
        w.fit_rms_m));
  return w;
}

int NextPow2(int v) {
  int p = 1;
  while (p < v) p <<= 1;
  return p;
}

}  // namespace

Result<ConfocalCube> ToConfocalCube(const PreparedCapture& prep, bool bins_pow2) {
  const ScanGeometry& g = prep.geometry;
  const double dp = prep.time.bin_width_m();
  const double p0 = prep.time.path_start_m();
  ConfocalCube cube;
  cube.bin_width_m = dp;
  // Bins before the prepared axis starts (p0 > 0) are zero; bins before path 0 (p0 < 0) are dropped.
  const double lead = p0 / dp;
  int bins = prep.time.bins + static_cast<int>(std::floor(lead));
  if (bins < 2) return InvalidArgumentError("time axis holds no positive optical paths");
  if (bins_pow2) bins = NextPow2(bins);
  cube.bins = bins;
  std::vector<float> col(std::max(bins, prep.time.bins));

  if (g.layout == ScanLayout::kConfocalGrid) {
    double x0 = 0, y0 = 0, dx = 0, dy = 0;
    UMBRA_RETURN_IF_ERROR(GridSpacing(g.laser_points, g.laser_grid, &x0, &y0, &dx, &dy));
    cube.nx = g.laser_grid.nx;
    cube.ny = g.laser_grid.ny;
    // Keep the cube's axes increasing.
    const bool flip_x = dx < 0, flip_y = dy < 0;
    cube.dx = std::abs(dx);
    cube.dy = std::abs(dy);
    cube.x0 = flip_x ? x0 + (cube.nx - 1) * dx : x0;
    cube.y0 = flip_y ? y0 + (cube.ny - 1) * dy : y0;
    cube.data.assign(static_cast<size_t>(cube.nx) * cube.ny * bins, 0.0f);
#pragma omp parallel for schedule(static)
    for (int ix = 0; ix < cube.nx; ++ix)
      for (int iy = 0; iy < cube.ny; ++iy) {
        const int m = ix * cube.ny + iy;
        const int cx = flip_x ? cube.nx - 1 - ix : ix, cy = flip_y ? cube.ny - 1 - iy : iy;
        float* out = cube.column(cx, cy);
        const float* in = prep.histogram(m);
        // out[b] = in at path (b + 0.5) dp, i.e. prepared bin b - lead.
        for (int b = 0; b < bins; ++b) {
          const double src = b - lead;
          const double fl = std::floor(src);
          const int i0 = static_cast<int>(fl);
          const float f = static_cast<float>(src - fl);
          const float a = (i0 >= 0 && i0 < prep.time.bins) ? in[i0] : 0.0f;
          const float c = (i0 + 1 >= 0 && i0 + 1 < prep.time.bins) ? in[i0 + 1] : 0.0f;
          out[b] = (1 - f) * a + f * c;
        }
      }
    cube.used["confocal"] = true;
    return cube;
  }

  // Non-confocal: midpoint approximation with normal-moveout re-timing, on the wall plane z = 0. Wall points
  // slightly off it are projected onto it and their paths corrected to first order (WallHeights).
  const int n = prep.num_measurements();
  UMBRA_ASSIGN_OR_RETURN(const WallHeights heights, MeasureWallHeights(g, dp));
  int nx = g.sensor_grid.nx, ny = g.sensor_grid.ny;
  if (nx < 2 || ny < 2)
    nx = ny = std::max(2, static_cast<int>(std::lround(std::sqrt(static_cast<double>(n)))));
  Eigen::Vector2d lo(1e30, 1e30), hi(-1e30, -1e30);
  for (int m = 0; m < n; ++m) {
    const MeasurementPair pr = g.pair(m);
    const Eigen::Vector2d mid = 0.5 * (g.laser_points[pr.laser] + g.sensor_points[pr.sensor]).head<2>();
    lo = lo.cwiseMin(mid);
    hi = hi.cwiseMax(mid);
  }
  cube.nx = nx;
  cube.ny = ny;
  cube.dx = std::max(hi.x() - lo.x(), 1e-6) / (nx - 1);
  cube.dy = std::max(hi.y() - lo.y(), 1e-6) / (ny - 1);
  cube.x0 = lo.x();
  cube.y0 = lo.y();
  cube.data.assign(static_cast<size_t>(nx) * ny * bins, 0.0f);
  std::vector<int> hits(static_cast<size_t>(nx) * ny, 0);
  for (int m = 0; m < n; ++m) {
    const MeasurementPair pr = g.pair(m);
    const Eigen::Vector2d l = g.laser_points[pr.laser].head<2>();  // projected onto z = 0
    const Eigen::Vector2d s = g.sensor_points[pr.sensor].head<2>();
    const Eigen::Vector2d mid = 0.5 * (l + s);
    const int ix = std::clamp(static_cast<int>(std::lround((mid.x() - cube.x0) / cube.dx)), 0, nx - 1);
    const int iy = std::clamp(static_cast<int>(std::lround((mid.y() - cube.y0) / cube.dy)), 0, ny - 1);
    const double offset2 = (l - s).squaredNorm();
    float* out = cube.column(ix, iy);
    const float* in = prep.histogram(m);
    for (int b = 0; b < bins; ++b) {
      const double dc = (b + 0.5) * dp;
      // The measured path is shorter than the projected points' by the heights of both wall points.
      const double measured = std::sqrt(dc * dc + offset2) - heights.PathChange(g, pr);
      const double src = (measured - p0) / dp - 0.5;
      const double fl = std::floor(src);
      const int i0 = static_cast<int>(fl);
      const float f = static_cast<float>(src - fl);
      const float a = (i0 >= 0 && i0 < prep.time.bins) ? in[i0] : 0.0f;
      const float c = (i0 + 1 >= 0 && i0 + 1 < prep.time.bins) ? in[i0 + 1] : 0.0f;
      out[b] += (1 - f) * a + f * c;
    }
    ++hits[static_cast<size_t>(ix) * ny + iy];
  }
  int empty = 0;
  for (int c = 0; c < nx * ny; ++c) {
    if (hits[c] == 0) {
      ++empty;
      continue;
    }
    float* out = cube.data.data() + static_cast<size_t>(c) * bins;
    for (int b = 0; b < bins; ++b) out[b] /= hits[c];
  }
  cube.used["confocal"] = false;
  cube.used["midpoint_approximation"] = true;
  cube.used["midpoint_grid"] = {nx, ny};
  cube.used["empty_midpoint_cells"] = empty;
  cube.used["wall_heights"] = heights.ToJson();
  return cube;
}

Bounds DefaultBounds(const PreparedCapture& prep) {
  const ScanGeometry& g = prep.geometry;
  const bool confocal = g.layout == ScanLayout::kConfocalGrid;
  const auto& pts = confocal ? g.laser_points : g.sensor_points;
  const GridSize grid = confocal ? g.laser_grid : g.sensor_grid;
  Eigen::Vector3d lo = pts[0], hi = pts[0];
  for (const auto& q : pts) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  // Grids: extend by half a cell so voxel centres fall on the scan points.
  const double hx = grid.nx > 1 ? 0.5 * (hi.x() - lo.x()) / (grid.nx - 1) : 0.0;
  const double hy = grid.ny > 1 ? 0.5 * (hi.y() - lo.y()) / (grid.ny - 1) : 0.0;
  Bounds b;
  b.xmin = lo.x() - hx;
  b.xmax = hi.x() + hx;
  b.ymin = lo.y() - hy;
  b.ymax = hi.y() + hy;
  const double p0 = prep.time.path_start_m();
  const double p1 = p0 + prep.time.bins * prep.time.bin_width_m();
  b.zmin = std::max(0.0, 0.5 * p0);
  b.zmax = 0.5 * p1;
  double z0 = 0, z1 = 0;
  if (prep.profile.DepthRange(prep.time, &z0, &z1) && z1 > b.zmin && z0 < b.zmax) {
    b.zmin = std::max(b.zmin, z0);
    b.zmax = std::min(b.zmax, z1);
  }
  b.zmin += hi.z();
  b.zmax += hi.z();
  return b;
}

}  // namespace umbra::recon
