// Applying a cal.json (`umbra calibrate`, docs/calibration.md) to a capture, for `umbra acquire
// --calibration`: the raw counts are kept; the capture carries the sensor model (per-point parts checked
// against its points); where cal.json has `time_zero_ps` the time axis is moved by their mean so that the
// wall returns land at the wall legs' time of flight (the per-point rest stays in `time_offset_ps`); where it
// has `geometry` (the galvo fit) its wall points replace the capture's.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/capture.h"
#include "core/sensor_model.h"
#include "core/status.h"

namespace umbra::tools {

struct CalibrationFile {
  std::string path;
  SensorModel model;
  nlohmann::json json;
};

// Reads and checks the file (before a scan starts, so that a bad file costs no scan).
Result<CalibrationFile> ReadCalibrationFile(const std::string& path);

// Errors name the file and the key whose size does not match the capture.
Status ApplyCalibration(const CalibrationFile& cal, Capture* capture);

}  // namespace umbra::tools
