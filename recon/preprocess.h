// Preparation shared by every method: sensor-model corrections (pile-up, background, gain, timing offsets),
// removal of the laser->wall and wall->sensor legs, temporal downsampling, gating of the direct light (found
// in the data by default, recon/time_profile.h); and
// the regular confocal cube the FFT methods work on (with the midpoint approximation for non-confocal data).
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "core/capture.h"
#include "core/status.h"
#include "recon/method.h"
#include "recon/time_profile.h"

namespace umbra::recon {

// Histograms after preparation: on a time axis whose t = 0 is the moment light leaves the laser point on
// the wall and that ends when it returns to the sensor point (includes_wall_legs == false).
struct PreparedCapture {
  ScanGeometry geometry;
  TimeAxis time;
  std::vector<float> histograms;                   // measurement-major, as Capture
  TimeProfile profile;                             // direct return, floor, noise and signal (before gating)
  nlohmann::json used = nlohmann::json::object();  // what was applied, for the report

  int num_measurements() const { return geometry.num_measurements(); }
  const float* histogram(int m) const { return histograms.data() + static_cast<size_t>(m) * time.bins; }
};

// Pile-up correction of one histogram (time.bins counts over the model's exposure): the inverse of the
// simulator's non-paralysable stationary pile-up (sim::InvertPileUp; Coates 1968 where at most one detection
// fits in a pulse), so the expected photons before dead time come back.
void CoatesCorrect(const SensorModel& model, const TimeAxis& time, float* histogram);

// Shifts a histogram later by `shift_bins` (fractional; linear interpolation, zeros enter).
void ShiftHistogram(const float* in, int bins, double shift_bins, float* out);

Result<PreparedCapture> Prepare(const Capture& capture, const ReconOptions& options);

// A confocal scan on a regular planar grid: data[(ix * ny + iy) * bins + t], t = 0 at optical path 0
// (bins of the prepared axis before its start are zero-filled), so bin t holds depth (t + 0.5) dz.
struct ConfocalCube {
  int nx = 0, ny = 0, bins = 0;
  double x0 = 0, y0 = 0;   // centre of grid point (0, 0), metres
  double dx = 0, dy = 0;   // grid spacing
  double bin_width_m = 0;  // optical path per bin (depth per bin is half of it)
  std::vector<float> data;
  nlohmann::json used = nlohmann::json::object();

  double depth_per_bin() const { return 0.5 * bin_width_m; }
  float* column(int ix, int iy) { return data.data() + (static_cast<size_t>(ix) * ny + iy) * bins; }
  const float* column(int ix, int iy) const {
    return data.data() + (static_cast<size_t>(ix) * ny + iy) * bins;
  }
};

// Confocal planar grids map directly. Other layouts on a plane z = 0 use the midpoint approximation: each
// (l, s) pair becomes a confocal sample at m = (l + s) / 2 (nearest cell of an nx x ny grid over the
// midpoints' extent, nx x ny the sensor grid or sqrt of the pair count), with its path d re-timed by the
// normal-moveout relation d_confocal = sqrt(d^2 - |l - s|^2) (exact for a point straight below m).
// Wall points off z = 0 by up to 3.41 bins are projected onto it and each path is lengthened by the
// points' heights h_l + h_s (first order; used["wall_heights"]); beyond that an error names the height.
// `bins_pow2`: pad the time axis with zeros up to a power of two (the LCT resampling operator).
Result<ConfocalCube> ToConfocalCube(const PreparedCapture& prepared, bool bins_pow2);

// The default reconstruction region of a prepared capture (see ReconOptions::volume): the scanned wall area
// and, in depth, the window the measured signal can come from (TimeProfile::DepthRange) within the depths
// the time axis reaches.
Bounds DefaultBounds(const PreparedCapture& prepared);

}  // namespace umbra::recon
