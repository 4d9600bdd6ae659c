#include "tools/calibrated_capture.h"

#include <fmt/format.h>

#include "calibration/calibrate.h"
#include "core/json_io.h"
#include "core/units.h"

namespace umbra::tools {

Result<CalibrationFile> ReadCalibrationFile(const std::string& path) {
  CalibrationFile cal;
  cal.path = path;
  UMBRA_ASSIGN_OR_RETURN(cal.model, ReadSensorModelFile(path));
  UMBRA_ASSIGN_OR_RETURN(cal.json, ReadJsonFile(path));
  if (cal.json.contains("time_zero_ps") && !cal.json["time_zero_ps"].is_array())
    return FormatError(path + ": time_zero_ps must be an array (ps per point)");
  return cal;
}

Status ApplyCalibration(const CalibrationFile& cal, Capture* capture) {
  const size_t points = static_cast<size_t>(capture->num_measurements());
  SensorModel model = cal.model;
  for (const auto& [name, values] :
       {std::pair{"gain", &model.gain}, {"time_offset_ps", &model.time_offset_ps}})
    if (!values->empty() && values->size() != points)
      return InvalidArgumentError(fmt::format("{}: {} has {} values for a capture of {} points", cal.path,
                                              name, values->size(), points));
  ScanGeometry geometry = capture->geometry;
  if (cal.json.contains("geometry")) {
    UMBRA_ASSIGN_OR_RETURN(geometry,
                           calibration::GeometryWithCalibration(geometry, cal.json["geometry"], cal.path));
  }
  TimeAxis time = capture->time;
  double shift_ps = 0;
  if (cal.json.contains("time_zero_ps")) {
    const nlohmann::json& zeros = cal.json["time_zero_ps"];
    if (zeros.size() != points)
      return InvalidArgumentError(fmt::format("{}: time_zero_ps has {} values for a capture of {} points",
                                              cal.path, zeros.size(), points));
    for (const auto& z : zeros) shift_ps += z.get<double>() / points;
    time.start_s -= PicosecondsToSeconds(shift_ps);
    for (double& offset : model.time_offset_ps) offset -= shift_ps;
  }
  capture->sensor_model = model;
  capture->geometry = geometry;
  capture->time = time;
  capture->provenance["calibration"] = {{"file", cal.path},
                                        {"time_axis_shift_ps", -shift_ps},
                                        {"geometry_from_calibration", cal.json.contains("geometry")}};
  return Status::Ok();
}

}  // namespace umbra::tools
