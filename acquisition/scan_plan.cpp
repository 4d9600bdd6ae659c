#include "acquisition/scan_plan.h"
#include "core/file_paths.h"

#include <fmt/format.h>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/json_fields.h"

namespace umbra::acquisition {
namespace {

Result<GridSize> ParseGrid(const nlohmann::json& j, const std::string& file, const char* key) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number_integer() || !j[1].is_number_integer()) {
    return FieldError(file, key, "must be [N, M] with two positive integers");
  }
  GridSize g{j[0].get<int>(), j[1].get<int>()};
  if (g.nx <= 0 || g.ny <= 0 || g.nx > 65536 || g.ny > 65536) {
    return FieldError(file, key, fmt::format("[{}, {}] must be positive (at most 65536)", g.nx, g.ny));
  }
  return g;
}

Result<std::pair<int, int>> ParseRange(const nlohmann::json& j, const std::string& file,
                                       const std::string& key) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number_integer() || !j[1].is_number_integer()) {
    return FieldError(file, key, "must be [first, last] grid cells");
  }
  return std::make_pair(j[0].get<int>(), j[1].get<int>());
}

// Cell (ix, iy) of step k of an nx x ny scan.
std::pair<int, int> Cell(int k, int nx, ScanOrder order) {
  const int iy = k / nx;
  int ix = k % nx;
  if (order == ScanOrder::kSerpentine && (iy % 2) == 1) ix = nx - 1 - ix;
  return {ix, iy};
}

}  // namespace

Status ScanPlan::Validate(const std::string& file) const {
  if (grid.nx <= 0 || grid.ny <= 0) return FieldError(file, "grid", "must be [N, M] with positive N and M");
  if (!(wall_size_m > 0) || !std::isfinite(wall_size_m)) {
    return FieldError(file, "wall_size_m", fmt::format("must be positive, got {}", wall_size_m));
  }
  if (dwell_s.has_value() == photons_per_point.has_value()) {
    return FieldError(file, "dwell_s", "give exactly one of dwell_s and photons_per_point");
  }
  if (dwell_s && !(*dwell_s > 0 && *dwell_s <= kMaxDwellS)) {
    return FieldError(file, "dwell_s",
                      fmt::format("must be positive and at most {} s, got {:.6g} (split longer integrations "
                                  "into repeats)",
                                  kMaxDwellS, *dwell_s));
  }
  if (photons_per_point && *photons_per_point == 0)
    return FieldError(file, "photons_per_point", "must be positive");
  if (photons_per_point && *photons_per_point > kMaxPhotonsPerPoint)
    return FieldError(
        file, "photons_per_point",
        fmt::format("{} is more than the limit of {:g}", *photons_per_point, kMaxPhotonsPerPoint));
  if (bins <= 0 || bins > 65535)
    return FieldError(file, "bins", fmt::format("{} is out of range 1..65535", bins));
  if (!(bin_width_ps > 0) || !std::isfinite(bin_width_ps)) {
    return FieldError(file, "bin_width_ps", fmt::format("must be positive, got {}", bin_width_ps));
  }
  if (laser_grid && mode == ScanMode::kConfocal) {
    return FieldError(file, "laser_grid", "only a non-confocal plan has a laser grid");
  }
  if (laser_grid && (laser_grid->nx <= 0 || laser_grid->ny <= 0)) {
    return FieldError(file, "laser_grid", "must be [N, M] with positive N and M");
  }
  if (repeats <= 0 || repeats > kMaxRepeats)
    return FieldError(file, "repeats", fmt::format("must be 1..{}, got {}", kMaxRepeats, repeats));
  if (region_of_interest) {
    const RegionOfInterest& r = *region_of_interest;
    if (r.x_first < 0 || r.x_last < r.x_first || r.x_last >= grid.nx) {
      return FieldError(file, "region_of_interest.x",
                        fmt::format("[{}, {}] is not inside 0..{}", r.x_first, r.x_last, grid.nx - 1));
    }
    if (r.y_first < 0 || r.y_last < r.y_first || r.y_last >= grid.ny) {
      return FieldError(file, "region_of_interest.y",
                        fmt::format("[{}, {}] is not inside 0..{}", r.y_first, r.y_last, grid.ny - 1));
    }
  }
  if (marker_mask == 0) return FieldError(file, "marker_mask", "must name at least one marker bit (1..15)");
  if (points_from == PointDelimiter::kSchedule && !dwell_s) {
    return FieldError(file, "points_from", "\"dwell\" needs dwell_s");
  }
  if (points_from == PointDelimiter::kPhotonCount && !photons_per_point) {
    return FieldError(file, "points_from", "\"photons\" needs photons_per_point");
  }
  if (channel < -1 || channel > 63)
    return FieldError(file, "channel", fmt::format("{} is out of range 0..63", channel));
  if (!std::isfinite(window_start_ps)) return FieldError(file, "window_start_ps", "must be finite");
  const double steps = static_cast<double>(num_measurements()) * repeats;
  if (steps > 1e8) return FieldError(file, "grid", fmt::format("{} scan steps is too many", steps));
  // The journal holds every step's histogram; bound it (and the scan's integration time) up front.
  if (steps * bins > kMaxJournalCounts)
    return FieldError(
        file, "repeats",
        fmt::format("{:g} steps x {} bins is more than {:g} counts in the journal; split the scan "
                    "into several plans",
                    steps, bins, kMaxJournalCounts));
  if (dwell_s && steps * *dwell_s > kMaxScanS)
    return FieldError(
        file, "dwell_s",
        fmt::format("{:g} steps x {:g} s is {:.3g} s of integration, more than the limit of {:g} s "
                    "(one week); split the scan into several plans (each resumable)",
                    steps, *dwell_s, steps * *dwell_s, kMaxScanS));
  return Status::Ok();
}

GridSize ScanPlan::scanned_grid() const {
  if (!region_of_interest) return grid;
  return {region_of_interest->nx(), region_of_interest->ny()};
}

int ScanPlan::num_measurements() const {
  const int lasers = laser_grid ? laser_grid->count() : 1;
  return scanned_grid().count() * lasers;
}

nlohmann::json ScanPlan::ToJson() const {
  nlohmann::json j = {
      {"mode", mode == ScanMode::kConfocal ? "confocal" : "nonconfocal"},
      {"grid", {grid.nx, grid.ny}},
      {"wall_size_m", wall_size_m},
      {"order", order == ScanOrder::kSerpentine ? "serpentine" : "raster"},
      {"bins", bins},
      {"bin_width_ps", bin_width_ps},
      {"repeats", repeats},
      {"points_from", points_from == PointDelimiter::kSchedule      ? "dwell"
                      : points_from == PointDelimiter::kPhotonCount ? "photons"
                                                                    : "marker"},
      {"marker_mask", marker_mask},
      {"window_start_ps", window_start_ps},
  };
  if (dwell_s) j["dwell_s"] = *dwell_s;
  if (photons_per_point) j["photons_per_point"] = *photons_per_point;
  if (laser_grid) j["laser_grid"] = {laser_grid->nx, laser_grid->ny};
  if (region_of_interest) {
    const RegionOfInterest& r = *region_of_interest;
    j["region_of_interest"] = {{"x", {r.x_first, r.x_last}}, {"y", {r.y_first, r.y_last}}};
  }
  if (channel >= 0) j["channel"] = channel;
  return j;
}

Result<ScanPlan> ParseScanPlan(const nlohmann::json& j, const std::string& file) {
  if (!j.is_object()) return FormatError(fmt::format("{}: a scan plan must be a JSON object", file));
  static const char* kKnown[] = {"mode",
                                 "grid",
                                 "wall_size_m",
                                 "order",
                                 "dwell_s",
                                 "photons_per_point",
                                 "bins",
                                 "bin_width_ps",
                                 "laser_grid",
                                 "repeats",
                                 "region_of_interest",
                                 "points_from",
                                 "marker_mask",
                                 "channel",
                                 "window_start_ps"};
  for (const auto& [key, value] : j.items()) {
    bool known = false;
    for (const char* k : kKnown) known = known || key == k;
    if (!known) return FieldError(file, key, "unknown key");
  }
  for (const char* required : {"mode", "grid", "wall_size_m", "bins", "bin_width_ps"}) {
    if (!j.contains(required)) return FieldError(file, required, "missing");
  }
  ScanPlan p;
  const std::string mode = j["mode"].is_string() ? j["mode"].get<std::string>() : "";
  if (mode == "confocal") {
    p.mode = ScanMode::kConfocal;
  } else if (mode == "nonconfocal") {
    p.mode = ScanMode::kNonConfocal;
  } else {
    return FieldError(file, "mode", "must be \"confocal\" or \"nonconfocal\"");
  }
  UMBRA_ASSIGN_OR_RETURN(p.grid, ParseGrid(j["grid"], file, "grid"));
  UMBRA_RETURN_IF_ERROR(ReadNumber(j, "wall_size_m", file, "", &p.wall_size_m));
  if (j.contains("order")) {
    const std::string order = j["order"].is_string() ? j["order"].get<std::string>() : "";
    if (order == "serpentine") {
      p.order = ScanOrder::kSerpentine;
    } else if (order == "raster") {
      p.order = ScanOrder::kRaster;
    } else {
      return FieldError(file, "order", "must be \"serpentine\" or \"raster\"");
    }
  }
  if (j.contains("dwell_s")) {
    double dwell_s = 0.0;
    UMBRA_RETURN_IF_ERROR(ReadNumber(j, "dwell_s", file, "", &dwell_s));
    p.dwell_s = dwell_s;
  }
  if (j.contains("photons_per_point")) {
    std::uint64_t photons = 0;
    UMBRA_RETURN_IF_ERROR(ReadUnsigned(j, "photons_per_point", file, "", &photons));
    p.photons_per_point = photons;
  }
  UMBRA_RETURN_IF_ERROR(ReadInteger(j, "bins", file, "", &p.bins));
  UMBRA_RETURN_IF_ERROR(ReadNumber(j, "bin_width_ps", file, "", &p.bin_width_ps));
  if (j.contains("laser_grid")) {
    UMBRA_ASSIGN_OR_RETURN(p.laser_grid, ParseGrid(j["laser_grid"], file, "laser_grid"));
  }
  UMBRA_RETURN_IF_ERROR(ReadInteger(j, "repeats", file, "", &p.repeats));
  if (j.contains("region_of_interest")) {
    const nlohmann::json& r = j["region_of_interest"];
    if (!r.is_object() || !r.contains("x") || !r.contains("y")) {
      return FieldError(file, "region_of_interest", "must be {\"x\": [first, last], \"y\": [first, last]}");
    }
    UMBRA_ASSIGN_OR_RETURN(const auto x, ParseRange(r["x"], file, "region_of_interest.x"));
    UMBRA_ASSIGN_OR_RETURN(const auto y, ParseRange(r["y"], file, "region_of_interest.y"));
    p.region_of_interest = RegionOfInterest{x.first, x.second, y.first, y.second};
  }
  if (j.contains("points_from")) {
    const std::string from = j["points_from"].is_string() ? j["points_from"].get<std::string>() : "";
    if (from == "marker") {
      p.points_from = PointDelimiter::kMarker;
    } else if (from == "dwell") {
      p.points_from = PointDelimiter::kSchedule;
    } else if (from == "photons") {
      p.points_from = PointDelimiter::kPhotonCount;
    } else {
      return FieldError(file, "points_from", "must be \"marker\", \"dwell\" or \"photons\"");
    }
  }
  if (j.contains("marker_mask")) {
    if (!j["marker_mask"].is_number_integer() || j["marker_mask"].get<int>() < 1 ||
        j["marker_mask"].get<int>() > 15) {
      return FieldError(file, "marker_mask", "must be an integer 1..15 (marker bits)");
    }
    p.marker_mask = static_cast<std::uint16_t>(j["marker_mask"].get<int>());
  }
  UMBRA_RETURN_IF_ERROR(ReadInteger(j, "channel", file, "", &p.channel));
  UMBRA_RETURN_IF_ERROR(ReadNumber(j, "window_start_ps", file, "", &p.window_start_ps));
  UMBRA_RETURN_IF_ERROR(p.Validate(file));
  return p;
}

Result<ScanPlan> ReadScanPlan(const std::string& path) {
  UMBRA_RETURN_IF_ERROR(CheckRegularFile(path));
  std::ifstream in(path);
  if (!in) return NotFoundError(fmt::format("{}: cannot open the scan plan", path));
  std::stringstream text;
  text << in.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return FormatError(fmt::format("{}: not valid JSON", path));
  return ParseScanPlan(j, path);
}

std::vector<std::int32_t> MeasurementOrder(const ScanPlan& plan) {
  const GridSize s = plan.scanned_grid();
  const GridSize l = plan.laser_grid.value_or(GridSize{1, 1});
  std::vector<std::int32_t> order;
  order.reserve(static_cast<size_t>(plan.num_steps()));
  for (int r = 0; r < plan.repeats; ++r) {
    for (int lk = 0; lk < l.count(); ++lk) {
      const auto [lx, ly] = Cell(lk, l.nx, plan.order);
      const int laser = lx * l.ny + ly;  // x-major, as ScanGeometry stores grids
      for (int k = 0; k < s.count(); ++k) {
        const auto [ix, iy] = Cell(k, s.nx, plan.order);
        const int sensor = ix * s.ny + iy;
        order.push_back(laser * s.count() + sensor);
      }
    }
  }
  return order;
}

Result<ScanGeometry> ScanPlanGeometry(const ScanPlan& plan) {
  UMBRA_RETURN_IF_ERROR(plan.Validate());
  ScanGeometry g;
  if (plan.mode == ScanMode::kConfocal) {
    g = ScanGeometry::ConfocalGrid(plan.grid, plan.wall_size_m);
  } else if (plan.laser_grid) {
    g = ScanGeometry::LaserSensorGrids(*plan.laser_grid, plan.wall_size_m, plan.grid, plan.wall_size_m);
  } else {
    g = ScanGeometry::SingleLaserGrid(Eigen::Vector3d::Zero(), plan.grid, plan.wall_size_m);
  }
  if (plan.region_of_interest) {
    const RegionOfInterest& r = *plan.region_of_interest;
    auto crop = [&](std::vector<Eigen::Vector3d>& v) {
      std::vector<Eigen::Vector3d> out;
      for (int ix = r.x_first; ix <= r.x_last; ++ix) {
        for (int iy = r.y_first; iy <= r.y_last; ++iy)
          out.push_back(v[static_cast<size_t>(ix * plan.grid.ny + iy)]);
      }
      v = std::move(out);
    };
    crop(g.sensor_points);
    crop(g.sensor_normals);
    if (plan.mode == ScanMode::kConfocal) {
      crop(g.laser_points);
      crop(g.laser_normals);
      g.laser_grid = plan.scanned_grid();
    }
    g.sensor_grid = plan.scanned_grid();
  }
  UMBRA_RETURN_IF_ERROR(g.Validate());
  return g;
}

}  // namespace umbra::acquisition
