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

#include "calibration/fit_plot.h"
#include "core/progress_callback.h"
#include "core/sensor_model.h"
#include "core/status.h"

namespace umbra::calibration {

enum class CalibrationKind { kIrf, kDeadTime, kAfterpulsing, kDark, kTiming, kGain, kGalvo };

const char* CalibrationKindName(CalibrationKind kind);
Result<CalibrationKind> ParseCalibrationKind(const std::string& name);

struct CalibrateOptions {
  CalibrationKind kind = CalibrationKind::kIrf;
  std::string input;
  IrfModel irf_model = IrfModel::kEmg;  // kind irf
  int channel = -1;                     // T2 kinds: -1 = the channel with the most photons
  double max_reduced_chi2 = 3.0;        // T2 kinds: the steady-light check (InterArrivalFitOptions)
  ProgressCallback progress;            // the steps done (reading the recording, fitting)
  Status Validate() const;
};

// What one kind contributes to cal.json.
struct CalibrationPart {
  nlohmann::json sensor_model = nlohmann::json::object();  // keys of the sensor model it sets
  nlohmann::json uncertainty = nlohmann::json::object();   // one standard deviation of each
  nlohmann::json extra = nlohmann::json::object();         // further top-level keys (time_zero_ps)
  std::optional<FitPlot> plot;
  std::string report;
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
};
Result<CalibrationState> ReadCalibrationState(const std::string& path);

}  // namespace umbra::calibration
