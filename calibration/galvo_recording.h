// The galvo calibration scans of a raw galvo folder (the layout core/galvo_io.cpp reads, DESIGN.md 3 and
// ../shared/data/README.md): data_laser.mat / data_detect.mat `counts` [>= 4096][bins] direct-return scans of
// the laser and the detection path (64 x 64 serpentine, 32 ps bins, the axis starting 436 bins after the
// absolute time zero), v_laser.mat / v_detect.mat `XY_real2` [2][4096] the commands in volts, and, where
// present, transformation.mat (`new_ori`, `R`: the galvo frame in the wall frame) and the lab's
// laserpoints.mat / detectpoints.mat [64][64][3] (read for comparison only).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/status.h"

namespace umbra::calibration {

struct GalvoPathScan {
  std::string what;                         // "laser" or "detect"
  std::vector<Eigen::Vector2d> volts;       // per scan step
  std::vector<double> times_ps;             // the direct return's round trip per step (NaN: too few counts)
  std::vector<int> measurement;             // the capture's measurement index of each step
  std::vector<Eigen::Vector3d> lab_points;  // the lab's wall points per step (empty when absent)
};

struct GalvoCalibrationScans {
  GalvoPathScan laser, detect;
  Eigen::Vector3d galvo_position{0.0, 0.0, -1.0};  // wall frame (transformation.mat), metres
  // The galvo frame in the wall frame (R of transformation.mat, the galvo looking along its -z).
  Eigen::Matrix3d orientation = Eigen::Matrix3d::Identity();
  double bin_width_ps = 32.0;
};

// A direct return's time in bins from the axis' start: the centroid of the counts above the median within
// 2 bins of the maximum (bin b is centred at b + 0.5), and its Poisson standard deviation (the counts'
// spread about it over their square root; the pixel locking of a centroid over few bins is not in it); NaN
// where fewer than 10 counts are there.
struct DirectReturnTime {
  double bins, sigma_bins;
};
DirectReturnTime DirectReturnCentroid(std::span<const double> histogram);

// Each step's direct-return time: its DirectReturnCentroid plus the axis' start.
Result<GalvoCalibrationScans> ReadGalvoCalibrationScans(const std::string& folder);

}  // namespace umbra::calibration
