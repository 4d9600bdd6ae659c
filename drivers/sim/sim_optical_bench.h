// SimOpticalBench: the simulated optical bench the simulated galvo and the simulated time tagger share. The
// galvo says where the beam points and posts a marker per scan point; the tagger reads both to synthesise the
// record stream of that point. It also holds the injected clock both devices run on.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <mutex>
#include <vector>

#include "drivers/clock.h"

namespace umbra::drivers {

struct MarkerEvent {
  int channel = 1;      // marker input 1..4
  double time_s = 0.0;  // on the bench clock
};

struct BeamState {
  bool on = false;  // false while the mirror moves (the laser is blanked) or before the first move
  Eigen::Vector3d laser_point = Eigen::Vector3d::Zero();   // wall point the galvo points at (metres)
  Eigen::Vector3d sensor_point = Eigen::Vector3d::Zero();  // where the SPAD looks
  double since_s = 0.0;                                    // bench time at which this state began
};

class SimOpticalBench {
 public:
  explicit SimOpticalBench(std::shared_ptr<Clock> clock) : clock_(std::move(clock)) {}
  Clock& clock() { return *clock_; }
  std::shared_ptr<Clock> shared_clock() const { return clock_; }

  // Non-confocal scans fix the SPAD's point; confocal ones (the default) look where the laser points.
  void SetFixedSensorPoint(const Eigen::Vector3d& point);
  void ClearFixedSensorPoint();

  // Galvo side. The beam is on once the laser mirror and (if there is one) the detection mirror settled.
  void BeamMoving(double time_s);
  void BeamSettled(const Eigen::Vector3d& laser_point, double time_s);
  // A detection galvo (non-confocal): while it moves the SPAD sees nothing useful; once settled the SPAD
  // looks at `sensor_point` (which then stays fixed, as with SetFixedSensorPoint).
  void SensorMoving(double time_s);
  void SensorSettled(const Eigen::Vector3d& sensor_point, double time_s);
  void PostMarker(int channel, double time_s);

  // Tagger side.
  BeamState beam() const;
  // Every beam state since the bench was made, in time order, from index `first` on.
  std::vector<BeamState> BeamHistory(size_t first) const;
  // The markers posted since the last call, in time order.
  std::vector<MarkerEvent> TakeMarkers();

 private:
  mutable std::mutex mutex_;
  std::shared_ptr<Clock> clock_;
  BeamState beam_;
  std::vector<BeamState> history_;
  bool laser_settled_ = false;
  bool sensor_settled_ = true;
  bool fixed_sensor_ = false;
  Eigen::Vector3d sensor_point_ = Eigen::Vector3d::Zero();
  std::vector<MarkerEvent> markers_;
};

}  // namespace umbra::drivers
