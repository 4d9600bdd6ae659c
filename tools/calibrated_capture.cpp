#include "tools/calibrated_capture.h"

#include <fmt/format.h>

#include "core/json_io.h"
#include "core/units.h"

namespace umbra::tools {

namespace {

Result<std::vector<Eigen::Vector3d>> PointsOf(const nlohmann::json& j, const std::string& what,
                                              size_t expected) {
  if (!j.is_array() || j.size() != expected)
    return InvalidArgumentError(
        fmt::format("{} has {} points for a capture of {}", what, j.is_array() ? j.size() : 0, expected));
  std::vector<Eigen::Vector3d> points;
  for (const auto& p : j) {
    if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() || !p[2].is_number())
      return InvalidArgumentError(what + ": every point must be [x, y, z] in metres");
    points.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  }
  return points;
}

}  // namespace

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
    const nlohmann::json& g = cal.json["geometry"];
    auto laser = PointsOf(g.value("laser_points", nlohmann::json()), cal.path + ": geometry.laser_points",
                          geometry.laser_points.size());
    if (!laser.ok()) return laser.status();
    geometry.laser_points = *laser;
    if (!geometry.sensor_points.empty() && g.contains("sensor_points")) {
      auto sensor =
          PointsOf(g["sensor_points"], cal.path + ": geometry.sensor_points", geometry.sensor_points.size());
      if (!sensor.ok()) return sensor.status();
      geometry.sensor_points = *sensor;
    }
    for (const char* key : {"laser_origin", "sensor_origin"})
      if (g.contains(key)) {
        auto origin = PointsOf(nlohmann::json::array({g[key]}), cal.path + ": geometry." + key, 1);
        if (!origin.ok()) return origin.status();
        (std::string(key) == "laser_origin" ? geometry.laser_origin : geometry.sensor_origin) = (*origin)[0];
      }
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
