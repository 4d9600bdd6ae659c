#include "drivers/sim/sim_optical_bench.h"

#include <algorithm>

namespace umbra::drivers {

void SimOpticalBench::SetFixedSensorPoint(const Eigen::Vector3d& point) {
  std::lock_guard<std::mutex> lock(mutex_);
  fixed_sensor_ = true;
  sensor_point_ = point;
  beam_.sensor_point = point;
}

void SimOpticalBench::ClearFixedSensorPoint() {
  std::lock_guard<std::mutex> lock(mutex_);
  fixed_sensor_ = false;
}

void SimOpticalBench::BeamMoving(double time_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  laser_settled_ = false;
  beam_.on = false;
  beam_.since_s = time_s;
  history_.push_back(beam_);
}

void SimOpticalBench::BeamSettled(const Eigen::Vector3d& laser_point, double time_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  laser_settled_ = true;
  beam_.on = sensor_settled_;
  beam_.laser_point = laser_point;
  beam_.sensor_point = fixed_sensor_ ? sensor_point_ : laser_point;
  beam_.since_s = time_s;
  history_.push_back(beam_);
}

void SimOpticalBench::SensorMoving(double time_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  sensor_settled_ = false;
  beam_.on = false;
  beam_.since_s = time_s;
  history_.push_back(beam_);
}

void SimOpticalBench::SensorSettled(const Eigen::Vector3d& sensor_point, double time_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  sensor_settled_ = true;
  fixed_sensor_ = true;
  sensor_point_ = sensor_point;
  beam_.on = laser_settled_;
  beam_.sensor_point = sensor_point;
  beam_.since_s = time_s;
  history_.push_back(beam_);
}

void SimOpticalBench::PostMarker(int channel, double time_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  markers_.push_back({channel, time_s});
}

BeamState SimOpticalBench::beam() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return beam_;
}

std::vector<BeamState> SimOpticalBench::BeamHistory(size_t first) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (first >= history_.size()) return {};
  return std::vector<BeamState>(history_.begin() + long(first), history_.end());
}

std::vector<MarkerEvent> SimOpticalBench::TakeMarkers() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<MarkerEvent> out;
  out.swap(markers_);
  std::stable_sort(out.begin(), out.end(),
                   [](const MarkerEvent& a, const MarkerEvent& b) { return a.time_s < b.time_s; });
  return out;
}

}  // namespace umbra::drivers
