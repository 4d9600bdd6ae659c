// The scan plan (`umbra acquire --plan PLAN.json`, DESIGN.md section 6): which wall points are visited in
// which order, for how long, and how their photons are histogrammed. Keys: `mode` ("confocal" |
// "nonconfocal"), `grid` [N, M], `wall_size_m`, `order` ("serpentine" | "raster"), `dwell_s` or
// `photons_per_point`, `bins`, `bin_width_ps`, optional `laser_grid` [N, M] (non-confocal), `repeats`
// (default 1), `region_of_interest` {"x": [first, last], "y": [first, last]} (grid cells, inclusive),
// and for recorded streams `points_from` ("marker" | "dwell" | "photons"), `marker_mask` (default 1),
// `channel` (default: all channels summed), `window_start_ps` (default 0).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "acquisition/point_options.h"
#include "core/scan_geometry.h"
#include "core/status.h"

namespace umbra::acquisition {

enum class ScanMode { kConfocal, kNonConfocal };
enum class ScanOrder { kSerpentine, kRaster };

// An inclusive rectangle of grid cells.
struct RegionOfInterest {
  int x_first = 0, x_last = 0, y_first = 0, y_last = 0;
  int nx() const { return x_last - x_first + 1; }
  int ny() const { return y_last - y_first + 1; }
};

struct ScanPlan {
  ScanMode mode = ScanMode::kConfocal;
  GridSize grid;
  double wall_size_m = 0.0;
  ScanOrder order = ScanOrder::kSerpentine;
  std::optional<double> dwell_s;
  std::optional<std::uint64_t> photons_per_point;
  int bins = 0;
  double bin_width_ps = 0.0;
  std::optional<GridSize> laser_grid;  // non-confocal: every laser point with every sensor point
  int repeats = 1;
  std::optional<RegionOfInterest> region_of_interest;
  // How a recorded stream marks its points.
  PointDelimiter points_from = PointDelimiter::kMarker;
  std::uint16_t marker_mask = 0x1;
  int channel = -1;  // -1: all channels summed
  double window_start_ps = 0.0;

  // Validate's bounds on the work a plan asks for; longer scans are split into several plans.
  static constexpr double kMaxDwellS = 3600;            // one hour per point
  static constexpr double kMaxScanS = 7 * 24 * 3600.0;  // a week of integration in all
  static constexpr int kMaxRepeats = 100000;
  static constexpr double kMaxPhotonsPerPoint = 1e10;
  static constexpr double kMaxJournalCounts = 1ull << 32;  // 16 GiB of journal
  // Errors name `file` and the field.
  Status Validate(const std::string& file = "scan plan") const;
  // Scanned cells of the sensor grid (the region of interest, or the whole grid).
  GridSize scanned_grid() const;
  // Measurements in the geometry (scanned sensor cells x laser points).
  int num_measurements() const;
  // Scan steps of one pass and of all repeats.
  int steps_per_repeat() const { return num_measurements(); }
  int num_steps() const { return steps_per_repeat() * repeats; }
  nlohmann::json ToJson() const;
};

Result<ScanPlan> ParseScanPlan(const nlohmann::json& j, const std::string& file);
Result<ScanPlan> ReadScanPlan(const std::string& path);

// The measurement index (as in ScanPlanGeometry's ScanGeometry::pair) of each scan step, in scan order,
// for all repeats. The fast axis is x; serpentine reverses every other line. Non-confocal with a laser
// grid: the laser steps over its grid in the same order, the sensor grid is scanned at each laser point.
std::vector<std::int32_t> MeasurementOrder(const ScanPlan& plan);

// The wall geometry the plan scans, built with core's ScanGeometry factories (a region of interest keeps
// its cells' positions on the full grid).
Result<ScanGeometry> ScanPlanGeometry(const ScanPlan& plan);

}  // namespace umbra::acquisition
