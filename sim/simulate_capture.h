// SimulateCapture: the whole `umbra simulate` pipeline as one function the CLI and the Python module call
// (DESIGN.md sections 2 and 4): place the scene, render it with the fast three-bounce renderer (or the path
// tracer for bounces > 3), scale to `photons` expected detected photons per scan point (mean over the
// points), apply the sensor model with Poisson noise (expected counts when noiseless), and record the scene
// YAML and the provenance.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/capture.h"
#include "core/mesh.h"
#include "core/progress_callback.h"
#include "core/scan_geometry.h"
#include "core/sensor_model.h"
#include "core/status.h"
#include "core/time_axis.h"
#include "sim/scenes.h"
#include "sim/sensor_response.h"

namespace umbra::sim {

struct SimulateOptions {
  std::string scene;  // "builtin:NAME" or a PLY/OBJ path (MakeScene)
  SceneOptions scene_options;
  GridSize grid{32, 32};               // sensor (and confocal) grid over wall_size_m
  std::optional<GridSize> laser_grid;  // set: non-confocal, every laser of this grid with every sensor
  double wall_size_m = 1.0;
  TimeAxis time{512, 16e-12, 0.0, false};
  Eigen::Vector3d laser_origin{0, 0, -1};
  Eigen::Vector3d sensor_origin{0, 0, -1};
  // Unset: the standard model, or the ideal detector when noiseless.
  std::optional<SensorModel> sensor;
  std::string sensor_model_file;  // where `sensor` came from ("" for none): error context and provenance
  double photons = 1e5;           // expected detected signal photons per scan point (mean)
  std::uint64_t seed = 0;
  bool noiseless = false;          // expected histograms (float) instead of sampled counts
  bool visibility = false;         // Embree self-occlusion in the fast renderer
  int bounces = 3;                 // 3: fast renderer; more: path tracer
  std::int64_t samples = 1 << 20;  // path tracer: subpaths per laser point
  // Path tracer: at most this many subpaths in all (samples x laser points); raise it for a long render.
  std::int64_t max_subpaths = std::int64_t{1} << 32;
  ProgressCallback progress;  // the path tracer's progress (the fast renderer takes well under a second)
  // Ranges, then the work the scan implies (histogram values, subpaths, the sensor model's period in bins),
  // checked before anything is allocated or rendered. Messages name the CLI's options.
  Status Validate() const;
};

struct SimulateSummary {
  Mesh scene;             // the placed scene in wall coordinates (ground truth for evaluation)
  nlohmann::json render;  // renderer name, seconds, ...
  double intensity_scale = 0.0;
  SensorSimulationSummary sensor;
};

Result<Capture> SimulateCapture(const SimulateOptions& options, SimulateSummary* summary = nullptr);

}  // namespace umbra::sim
