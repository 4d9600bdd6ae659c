// A brief report of what a capture holds (`umbra info`, `umbra convert`).
#pragma once

#include <nlohmann/json.hpp>

#include "core/capture.h"

namespace umbra {

// Keys: layout, laser_grid, sensor_grid, laser_points, sensor_points, measurements, bins, bin_width_ps,
// t_start_ps, path_start_m, includes_wall_legs, raw_counts, total_counts, peak_bin, peak_bin_time_ps,
// wall_extent_m {x, y, z: [min, max]} of the sensor points (and laser_extent_m), sensor_model,
// acquisition_order, auxiliary (name -> shape), provenance.
nlohmann::json SummarizeCapture(const Capture& c);

}  // namespace umbra
