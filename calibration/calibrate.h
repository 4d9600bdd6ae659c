// One `umbra calibrate --kind K` run: reads the recording kind K needs, fits its part of the sensor model
// (with uncertainties) and the picture of the fit. The parts (cal.json keys of DESIGN.md section 6):
//   irf           irf {model, sigma_ps, tau_ps, offset_ps, fwhm_ps} (gaussian | emg | table) from a direct
//                 reflection (jitter .mat, T3 PTU, a capture's summed direct return)
//   deadtime      dead_time_ns          } from the inter-arrival histogram of a T2 PTU under steady light
//   afterpulsing  afterpulsing_probability, afterpulsing_tau_ns }
//   dark          dark_count_rate_hz    } (laser off: the primary rate is the dark count rate)
//   timing        time_offset_ps per point (+ time_zero_ps, the wall return's time) from a capture's direct
//                 returns, with the IRF's shape (of cal.json when calibrated, else fitted to the sum)
//   gain          gain per point from a flat-field capture (counts relative to their mean)
//   galvo         top-level `geometry` (wall points per scan point) and `galvo` (the fitted command -> wall
//                 mappings) from a galvo folder's direct-return scans of the laser and detection paths
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "calibration/fit_plot.h"
#include "core/progress_callback.h"
#include "core/scan_geometry.h"
#include "core/sensor_model.h"
#include "core/status.h"

namespace umbra::calibration {

enum class CalibrationKind { kIrf, kDeadTime, kAfterpulsing, kDark, kTiming, kGain, kGalvo };

const char* CalibrationKindName(CalibrationKind kind);
Result<CalibrationKind> ParseCalibrationKind(const std::string& name);

struct CalibrateOptions {
  CalibrationKind kind = CalibrationKind::kIrf;
  std::string input;
  IrfModel irf_model = IrfModel::kEmg;     // kind irf
  int channel = -1;                        // T2 kinds: -1 = the channel with the most photons
  double max_reduced_chi2 = 3.0;           // T2 kinds: the steady-light check (InterArrivalFitOptions)
  double galvo_mirror_separation_m = 0.0;  // galvo: X to Y mirror (the data sheet's), held
  bool galvo_fit_tilt = false;             // galvo: fit the wall's tilt about the galvo's y axis
  // timing: cal.json's `geometry` (the galvo kind's wall points; null: none), whose wall legs are used
  // instead of the capture's points.
  nlohmann::json wall_geometry;
  ProgressCallback progress;  // the steps done (reading the recording, fitting)
  Status Validate() const;
};

// What one kind contributes to cal.json.
struct CalibrationPart {
  nlohmann::json sensor_model = nlohmann::json::object();  // keys of the sensor model it sets
  nlohmann::json uncertainty = nlohmann::json::object();   // one standard deviation of each
  nlohmann::json extra = nlohmann::json::object();         // further top-level keys (time_zero_ps)
  std::optional<FitPlot> plot;
  std::string report;
  // One line per estimate determined worse than a third of its accuracy target (docs/calibration.md): the
  // recording is too short to reach it.
  std::vector<std::string> warnings;
};

// `current` is the model cal.json holds so far (`irf_calibrated`: its IRF came from a calibration).
Result<CalibrationPart> Calibrate(const CalibrateOptions& options, const SensorModel& current,
                                  bool irf_calibrated);

// Merges `part` into the cal.json at `path` (created when absent): the sensor model's and the uncertainty's
// keys are replaced by the part's, the others kept; `calibrations.<kind>` records the input and the report.
// The merged model is validated before anything is written; the write is atomic.
Status MergeCalibration(const std::string& path, CalibrationKind kind, const std::string& input,
                        const CalibrationPart& part);

// The model and calibrated kinds of an existing cal.json (a fresh default model when `path` is absent).
struct CalibrationState {
  SensorModel model;
  nlohmann::json calibrations = nlohmann::json::object();
  nlohmann::json geometry;  // the galvo kind's (null when absent)
};
Result<CalibrationState> ReadCalibrationState(const std::string& path);

// `count` wall points [x, y, z] (metres) of a cal.json `geometry` key; `what` names the key in errors.
Result<std::vector<Eigen::Vector3d>> WallPointsFromJson(const nlohmann::json& points, const std::string& what,
                                                        size_t count);

// A capture's geometry with cal.json's `geometry` (laser, sensor points and origins) put in; errors name
// `file` and the key whose size does not match.
Result<ScanGeometry> GeometryWithCalibration(const ScanGeometry& geometry, const nlohmann::json& calibrated,
                                             const std::string& file);

}  // namespace umbra::calibration
