// The albedo nuisance of the diagnosis: the hidden scene's reflectance (and the mesh's extent) differs from
// the given mesh's smoothly across the scan, so every fit carries a per-point gain exp(sum_j c_j
// phi_j(u, v)), a polynomial over the wall coordinates (u, v in [-1, 1]) of its log, its coefficients free
// beside the effects' parameters (effect_fit.h), in the base fit and in every trial alike. A spatial albedo
// difference is then absorbed by the model instead of being named `gain_drift`, which is fitted on what is
// left of the scan order: its component orthogonal to the polynomial (ScanOrderBeyondAlbedo). In a
// serpentine scan that is the fast-axis ramp whose direction flips every row, which no smooth albedo
// pattern has; in a raster scan nothing is left (a drift over a raster is a linear gradient over the wall:
// not identifiable).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "core/scan_geometry.h"
#include "core/sensor_model.h"

namespace umbra::recon::diagnose {

class AlbedoNuisance {
 public:
  AlbedoNuisance() = default;  // no terms
  // Polynomial terms of total degree 1..`degree` (0: none) over the wall coordinates of each measurement
  // (confocal: its point; non-confocal: the midpoint of its laser and sensor points).
  AlbedoNuisance(const ScanGeometry& geometry, int measurements, int degree);

  int terms() const { return static_cast<int>(names_.size()); }
  const std::vector<std::string>& names() const { return names_; }  // "u", "v", "u*v", "u^2", ...
  // The terms' values at measurement m.
  std::span<const double> basis(int m) const { return phi_[m]; }
  // The log gain of measurement m for `coefficients` (one per term).
  double LogGain(std::span<const double> coefficients, int m) const;
  // Multiplies `model`'s gain per point by the nuisance's for `coefficients`.
  void ApplyTo(std::span<const double> coefficients, SensorModel* model) const;

  // `scan_position` (per measurement, in [0, 1]) minus its least-squares fit by a constant and the
  // polynomial terms: the part of the scan order no albedo pattern explains.
  std::vector<double> ScanOrderBeyondAlbedo(std::span<const double> scan_position) const;

 private:
  std::vector<std::string> names_;
  std::vector<std::vector<double>> phi_;  // [measurement][term]
};

}  // namespace umbra::recon::diagnose
