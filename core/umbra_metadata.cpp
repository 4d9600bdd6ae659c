// Format 2 of the native file's Umbra part: root-group attributes (docs/formats.md). tal's reader
// (tal/io/capture_data.py) reads only the file's top-level datasets, so it opens these files unchanged.
//   umbra                    JSON text: format_version, time (exact seconds), geometry (layout, grids),
//                            sensor_model, provenance, auxiliary (the names of the arrays below)
//   umbra_acquisition_order  int32 (N)
//   umbra_raw_counts         uint32 in H's shape, only when the raw counts differ from H's histograms
//   umbra_auxiliary:NAME     float64 in the array's shape
#include <fmt/format.h>

#include <limits>

#include "core/internal/capture_readers.h"
#include "core/internal/umbra_metadata.h"
#include "core/json_fields.h"

namespace umbra::internal {

namespace {

constexpr const char* kAcquisitionOrder = "umbra_acquisition_order";
constexpr const char* kRawCounts = "umbra_raw_counts";
std::string AuxiliaryAttribute(const std::string& name) { return "umbra_auxiliary:" + name; }

Result<GridSize> GridFromJson(const nlohmann::json& geometry, const char* key, const std::string& where) {
  std::vector<double> v;
  UMBRA_RETURN_IF_ERROR(ReadNumberArray(geometry, key, where, "geometry.", &v));
  if (v.size() != 2 || v[0] != static_cast<int>(v[0]) || v[1] != static_cast<int>(v[1]))
    return FieldError(where, std::string("geometry.") + key, "expected [nx, ny] integers");
  return GridSize{static_cast<int>(v[0]), static_cast<int>(v[1])};
}

}  // namespace

Result<ScanLayout> LayoutFromName(const h5::File& f, const std::string& where, const std::string& name) {
  for (ScanLayout l : {ScanLayout::kConfocalGrid, ScanLayout::kSingleLaserGrid, ScanLayout::kLaserSensorGrids,
                       ScanLayout::kSensorList, ScanLayout::kPairList})
    if (name == ScanLayoutName(l)) return l;
  return f.Error(where, fmt::format("unknown layout '{}'", name));
}

Result<std::vector<std::uint32_t>> CountsFromIntegers(const h5::File&, const std::string& where,
                                                      const std::vector<std::int64_t>& values) {
  std::vector<std::uint32_t> counts(values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    if (values[i] < 0 || values[i] > std::numeric_limits<std::uint32_t>::max())
      return FormatError(fmt::format("{}: count {} is outside 0..2^32-1", where, values[i]));
    counts[i] = static_cast<std::uint32_t>(values[i]);
  }
  return counts;
}

Result<UmbraMetadata> ReadUmbraAttributes(const h5::File& f, const std::vector<hsize_t>& h_shape) {
  const std::string where = fmt::format("{}: attribute '{}'", f.path(), kUmbraAttribute);
  UMBRA_ASSIGN_OR_RETURN(std::string text, f.ReadStringAttribute("/", kUmbraAttribute));
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return FormatError(where + ": is not a JSON object");
  double version = 0;
  UMBRA_RETURN_IF_ERROR(ReadNumber(j, "format_version", where, "", &version));
  if (version != kNativeFormatVersion)
    return FormatError(fmt::format("{}: format_version {} is not {} (written by a newer Umbra?)", where,
                                   version, kNativeFormatVersion));
  UmbraMetadata m;
  if (j.contains("time")) {
    double w = 0, s = 0;
    UMBRA_RETURN_IF_ERROR(ReadNumber(j["time"], "bin_width_s", where, "time.", &w));
    UMBRA_RETURN_IF_ERROR(ReadNumber(j["time"], "start_s", where, "time.", &s));
    m.bin_width_s = w;
    m.start_s = s;
  }
  if (j.contains("geometry")) {
    const nlohmann::json& g = j["geometry"];
    std::string layout;
    UMBRA_RETURN_IF_ERROR(ReadString(g, "layout", where, "geometry.", &layout));
    if (!layout.empty()) {
      UMBRA_ASSIGN_OR_RETURN(m.layout, LayoutFromName(f, "umbra: geometry.layout", layout));
    }
    if (g.contains("laser_grid")) {
      UMBRA_ASSIGN_OR_RETURN(m.laser_grid, GridFromJson(g, "laser_grid", where));
    }
    if (g.contains("sensor_grid")) {
      UMBRA_ASSIGN_OR_RETURN(m.sensor_grid, GridFromJson(g, "sensor_grid", where));
    }
  }
  if (j.contains("sensor_model")) {
    UMBRA_ASSIGN_OR_RETURN(m.sensor_model, SensorModelFromJson(j["sensor_model"], where + ": sensor_model"));
  }
  if (j.contains("provenance")) m.provenance = j["provenance"];
  if (f.HasAttribute("/", kRawCounts)) {
    std::vector<hsize_t> shape;
    UMBRA_ASSIGN_OR_RETURN(std::vector<std::int64_t> wide,
                           f.ReadAttribute<std::int64_t>("/", kRawCounts, &shape, true));
    const std::string at = fmt::format("{}: attribute '{}'", f.path(), kRawCounts);
    if (shape != h_shape) return FormatError(at + ": shape differs from 'H'");
    UMBRA_ASSIGN_OR_RETURN(m.raw_counts, CountsFromIntegers(f, at, wide));
  }
  if (f.HasAttribute("/", kAcquisitionOrder)) {
    UMBRA_ASSIGN_OR_RETURN(m.acquisition_order,
                           f.ReadAttribute<std::int32_t>("/", kAcquisitionOrder, nullptr, true));
  }
  if (j.contains("auxiliary")) {
    if (!j["auxiliary"].is_array()) return FieldError(where, "auxiliary", "expected a list of names");
    for (const nlohmann::json& name : j["auxiliary"]) {
      if (!name.is_string()) return FieldError(where, "auxiliary", "expected a list of names");
      AuxiliaryArray a;
      std::vector<hsize_t> s;
      UMBRA_ASSIGN_OR_RETURN(a.values, f.ReadAttribute<double>("/", AuxiliaryAttribute(name), &s));
      a.shape.assign(s.begin(), s.end());
      m.auxiliary[name] = std::move(a);
    }
  }
  return m;
}

Status WriteUmbraAttributes(const Capture& c, const std::vector<hsize_t>& h_shape, bool raw_counts_apart,
                            h5::File& f) {
  const ScanGeometry& g = c.geometry;
  nlohmann::json j = {{"format_version", kNativeFormatVersion},
                      {"time", {{"bin_width_s", c.time.bin_width_s}, {"start_s", c.time.start_s}}},
                      {"geometry",
                       {{"layout", ScanLayoutName(g.layout)},
                        {"laser_grid", {g.laser_grid.nx, g.laser_grid.ny}},
                        {"sensor_grid", {g.sensor_grid.nx, g.sensor_grid.ny}}}},
                      {"H", !c.has_raw_counts() ? "expected or processed counts (float32)"
                            : raw_counts_apart  ? "processed counts (float32); raw counts in umbra_raw_counts"
                                                : "raw counts (uint32)"},
                      {"provenance", c.provenance},
                      {"auxiliary", nlohmann::json::array()}};
  if (c.sensor_model) j["sensor_model"] = SensorModelToJson(*c.sensor_model);
  for (const auto& [name, a] : c.auxiliary) {
    size_t n = 1;
    for (size_t d : a.shape) n *= d;
    if (n != a.values.size())
      return InvalidArgumentError(fmt::format("{}: auxiliary array '{}' has {} values for shape of {}",
                                              f.path(), name, a.values.size(), n));
    j["auxiliary"].push_back(name);
    UMBRA_RETURN_IF_ERROR(f.WriteAttribute("/", AuxiliaryAttribute(name),
                                           std::vector<hsize_t>(a.shape.begin(), a.shape.end()), a.values));
  }
  if (!c.acquisition_order.empty())
    UMBRA_RETURN_IF_ERROR(
        f.WriteAttribute("/", kAcquisitionOrder, {hsize_t(c.acquisition_order.size())}, c.acquisition_order));
  if (raw_counts_apart) {
    const size_t bins = static_cast<size_t>(c.time.bins);
    UMBRA_RETURN_IF_ERROR(f.WriteAttribute("/", kRawCounts, h_shape,
                                           TimeFirst(c.raw_counts, c.raw_counts.size() / bins, bins)));
  }
  return f.WriteStringAttribute("/", kUmbraAttribute, j.dump());
}

}  // namespace umbra::internal
