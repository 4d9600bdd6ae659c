// Capture: one NLOS measurement set, the object every module passes around. Histograms for each
// (laser, sensor) pair of a ScanGeometry on a TimeAxis, the exact integer counts where they were counted,
// the sensor model they were taken (or simulated) with, and where they came from.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/scan_geometry.h"
#include "core/sensor_model.h"
#include "core/status.h"
#include "core/time_axis.h"

namespace umbra {

// A named numeric array carried along with a capture (e.g. galvo voltages per point), written as
// the root attribute umbra_auxiliary:NAME in the native file.
struct AuxiliaryArray {
  std::vector<size_t> shape;  // C order
  std::vector<double> values;
};

struct Capture {
  ScanGeometry geometry;
  TimeAxis time;
  // Measurement-major: histograms[m * time.bins + t], m as in ScanGeometry::pair(m). Float: expected
  // counts from the simulator, or processed (e.g. calibrated) counts.
  std::vector<float> histograms;
  // Exact photon counts as recorded, same layout; empty when the capture holds only expectations.
  std::vector<std::uint32_t> raw_counts;
  std::optional<SensorModel> sensor_model;
  // The order in which measurements were acquired (acquisition_order[k] = measurement index of step k),
  // e.g. serpentine scans. Empty: index order.
  std::vector<std::int32_t> acquisition_order;
  std::map<std::string, AuxiliaryArray> auxiliary;
  std::string scene_info;  // YAML text, tal's `scene_info`
  // Where it came from: source file and format, software version, command line, scene, seed, devices ...
  nlohmann::json provenance = nlohmann::json::object();

  int num_measurements() const { return geometry.num_measurements(); }
  std::span<const float> histogram(int m) const {
    return {histograms.data() + static_cast<size_t>(m) * time.bins, static_cast<size_t>(time.bins)};
  }
  std::span<float> histogram(int m) {
    return {histograms.data() + static_cast<size_t>(m) * time.bins, static_cast<size_t>(time.bins)};
  }
  bool has_raw_counts() const { return !raw_counts.empty(); }

  // An all-zero capture of the right size for `geometry` and `time`.
  static Capture Zeros(ScanGeometry geometry, TimeAxis time);
  // Sets the float histograms from the raw counts.
  void HistogramsFromRawCounts();

  // Histogram values beyond this (or NaN, Inf) are damage, not light: Validate refuses them.
  static constexpr double kMaxHistogramValue = 1e30;
  // Checks sizes, geometry and time axis, finite histograms, a sensor model with one gain per measurement
  // (or none) and an acquisition order of whole passes over the measurements.
  Status Validate() const;
};

}  // namespace umbra
