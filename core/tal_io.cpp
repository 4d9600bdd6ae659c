// The native capture file: the tal layout (github.com/diegoroyo/tal, tal/io/capture_data.py) plus Umbra's
// /umbra group. See docs/formats.md for every dataset.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/internal/capture_readers.h"
#include "core/units.h"

namespace umbra::internal {

namespace {

// tal.enums.HFormat and tal.enums.GridFormat: names and values exactly as tal defines them.
enum TalHFormat { kUnknownH = 0, kTSxSy = 1, kTLxLySxSy = 2, kTSi = 3, kTLiSi = 4 };
enum TalGridFormat { kUnknownGrid = 0, kN3 = 1, kXY3 = 2 };
const std::vector<std::pair<std::string, int>> kHFormatMembers = {
    {"UNKNOWN", 0}, {"T_Sx_Sy", 1}, {"T_Lx_Ly_Sx_Sy", 2}, {"T_Si", 3}, {"T_Li_Si", 4}};
const std::vector<std::pair<std::string, int>> kGridFormatMembers = {
    {"UNKNOWN", 0}, {"N_3", 1}, {"X_Y_3", 2}};

const char* HFormatName(int f) {
  for (const auto& [name, value] : kHFormatMembers)
    if (value == f) return name.c_str();
  return "invalid";
}

int HRank(int h_format) {
  switch (h_format) {
    case kTSxSy:
      return 3;
    case kTLxLySxSy:
      return 5;
    case kTSi:
      return 2;
    case kTLiSi:
      return 3;
  }
  return -1;
}

template <typename T>
std::vector<T> TimeFirst(const std::vector<T>& measurement_major, size_t measurements, size_t bins) {
  std::vector<T> out(measurement_major.size());
  ForEachTiled(measurements, bins,
               [&](size_t m, size_t t) { out[t * measurements + m] = measurement_major[m * bins + t]; });
  return out;
}

template <typename T>
std::vector<T> MeasurementMajor(const std::vector<T>& time_first, size_t measurements, size_t bins) {
  std::vector<T> out(time_first.size());
  ForEachTiled(bins, measurements,
               [&](size_t t, size_t m) { out[m * bins + t] = time_first[t * measurements + m]; });
  return out;
}

struct Points {
  std::vector<Eigen::Vector3d> xyz;
  std::vector<hsize_t> grid;  // the shape without the trailing 3
};

Result<Points> ReadPoints(const h5::File& f, const std::string& name) {
  std::vector<hsize_t> shape;
  UMBRA_ASSIGN_OR_RETURN(std::vector<double> v, f.Read<double>(name, &shape));
  if (shape.empty() || shape.back() != 3) return f.Error(name, "expected points shaped (..., 3)");
  Points p;
  p.grid.assign(shape.begin(), shape.end() - 1);
  const size_t n = v.size() / 3;
  p.xyz.resize(n);
  for (size_t i = 0; i < n; ++i) p.xyz[i] = Eigen::Vector3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  for (const auto& q : p.xyz)
    if (!q.allFinite()) return f.Error(name, "holds a coordinate that is not finite");
  return p;
}

// Normals with the same count as `count`, or +z when the dataset is absent.
Result<std::vector<Eigen::Vector3d>> ReadNormals(const h5::File& f, const std::string& name, size_t count) {
  if (!f.Has(name)) return std::vector<Eigen::Vector3d>(count, Eigen::Vector3d::UnitZ());
  UMBRA_ASSIGN_OR_RETURN(Points p, ReadPoints(f, name));
  if (p.xyz.size() != count)
    return f.Error(name, fmt::format("holds {} normals for {} points", p.xyz.size(), count));
  for (auto& n : p.xyz) {
    const double len = n.norm();
    if (!(len > 0)) return f.Error(name, "holds a zero normal");
    n /= len;
  }
  return p.xyz;
}

// tal's `sensor_xyz` / `laser_xyz`: three numbers, or h5py.Empty (None).
Result<Eigen::Vector3d> ReadOrigin(const h5::File& f, const std::string& name) {
  if (!f.Has(name)) return Eigen::Vector3d(Eigen::Vector3d::Zero());
  UMBRA_ASSIGN_OR_RETURN(h5::DatasetInfo info, f.Info(name));
  if (info.is_null) return Eigen::Vector3d(Eigen::Vector3d::Zero());
  UMBRA_ASSIGN_OR_RETURN(std::vector<double> v, f.Read<double>(name));
  if (v.size() != 3) return f.Error(name, fmt::format("expected 3 coordinates, got {}", v.size()));
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

Result<double> ReadOptionalScalar(const h5::File& f, const std::string& name, double fallback) {
  if (!f.Has(name)) return fallback;
  UMBRA_ASSIGN_OR_RETURN(h5::DatasetInfo info, f.Info(name));
  if (info.is_null) return fallback;
  return f.ReadScalar(name);
}

Result<ScanLayout> LayoutFromName(const h5::File& f, const std::string& name) {
  for (ScanLayout l : {ScanLayout::kConfocalGrid, ScanLayout::kSingleLaserGrid, ScanLayout::kLaserSensorGrids,
                       ScanLayout::kSensorList, ScanLayout::kPairList})
    if (name == ScanLayoutName(l)) return l;
  return f.Error("umbra/geometry/layout", fmt::format("unknown layout '{}'", name));
}

// numpy.allclose with its default tolerances, tal's confocal test.
bool AllClose(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (std::abs(a[i][k] - b[i][k]) > 1e-8 + 1e-5 * std::abs(b[i][k])) return false;
  return true;
}

GridSize Grid2(const std::vector<hsize_t>& dims, size_t first) {
  return GridSize{static_cast<int>(dims[first]), static_cast<int>(dims[first + 1])};
}

}  // namespace

std::string CaptureFormatVersion() { return "1"; }

Result<Capture> ReadTalCapture(const h5::File& f) {
  const std::string& path = f.path();
  UMBRA_ASSIGN_OR_RETURN(h5::DatasetInfo hinfo, f.Info("H"));
  if (hinfo.is_null) return f.Error("H", "is empty");
  if (hinfo.type_class != H5T_FLOAT && hinfo.type_class != H5T_INTEGER)
    return f.Error("H", "expected numbers (float or integer histograms)");
  const int rank = static_cast<int>(hinfo.shape.size());
  int h_format = kUnknownH;
  if (f.Has("H_format")) {
    UMBRA_ASSIGN_OR_RETURN(double v, f.ReadScalar("H_format"));
    // Range first: casting a NaN or huge double to int is undefined.
    if (v >= 0 && v <= kTLiSi && v == std::floor(v)) h_format = static_cast<int>(v);
    if (HRank(h_format) < 0) return f.Error("H_format", fmt::format("unsupported value {}", v));
  } else {
    h_format = rank == 3 ? kTSxSy : rank == 5 ? kTLxLySxSy : rank == 2 ? kTSi : kUnknownH;
    if (h_format == kUnknownH) return f.Error("H", fmt::format("rank {} without H_format", rank));
  }
  if (rank != HRank(h_format))
    return f.Error("H", fmt::format("H_format {} needs rank {}, got rank {}", HFormatName(h_format),
                                    HRank(h_format), rank));
  for (hsize_t d : hinfo.shape)
    if (d == 0) return f.Error("H", "has an empty dimension");
  const size_t bins = hinfo.shape[0];
  size_t measurements = 1;
  for (int i = 1; i < rank; ++i) measurements *= hinfo.shape[i];
  if (bins > static_cast<size_t>(std::numeric_limits<int>::max()))
    return f.Error("H", "has too many time bins");

  // Geometry.
  UMBRA_ASSIGN_OR_RETURN(Points sensors, ReadPoints(f, "sensor_grid_xyz"));
  UMBRA_ASSIGN_OR_RETURN(Points lasers, ReadPoints(f, "laser_grid_xyz"));
  Capture c;
  ScanGeometry& g = c.geometry;
  g.sensor_points = sensors.xyz;
  g.laser_points = lasers.xyz;
  UMBRA_ASSIGN_OR_RETURN(g.sensor_origin, ReadOrigin(f, "sensor_xyz"));
  UMBRA_ASSIGN_OR_RETURN(g.laser_origin, ReadOrigin(f, "laser_xyz"));
  const size_t ns = sensors.xyz.size(), nl = lasers.xyz.size();
  auto need_sensors = [&](size_t n) -> Status {
    if (ns != n)
      return f.Error("sensor_grid_xyz", fmt::format("holds {} points but H has {} sensor positions", ns, n));
    return Status::Ok();
  };
  std::optional<ScanLayout> stored_layout;
  if (f.Has("umbra/geometry/layout")) {
    UMBRA_ASSIGN_OR_RETURN(std::string name, f.ReadString("umbra/geometry/layout"));
    UMBRA_ASSIGN_OR_RETURN(ScanLayout l, LayoutFromName(f, name));
    stored_layout = l;
  }
  switch (h_format) {
    case kTSxSy: {
      g.sensor_grid = Grid2(hinfo.shape, 1);
      UMBRA_RETURN_IF_ERROR(need_sensors(measurements));
      if (stored_layout)
        g.layout = *stored_layout;
      else if (nl == 1)
        g.layout = ScanLayout::kSingleLaserGrid;
      else if (AllClose(lasers.xyz, sensors.xyz))
        g.layout = ScanLayout::kConfocalGrid;
      else if (nl == ns)
        g.layout = ScanLayout::kPairList;  // tal: "laser paired to sensor", not confocal
      else
        return f.Error("laser_grid_xyz",
                       fmt::format("{} laser points do not pair with {} sensor points", nl, ns));
      if (g.layout == ScanLayout::kSingleLaserGrid)
        g.laser_grid = {1, 1};
      else if (g.layout == ScanLayout::kConfocalGrid || g.layout == ScanLayout::kPairList)
        g.laser_grid = g.sensor_grid;
      else
        return f.Error("umbra/geometry/layout",
                       fmt::format("'{}' does not fit H_format T_Sx_Sy", ScanLayoutName(g.layout)));
      break;
    }
    case kTLxLySxSy: {
      g.layout = ScanLayout::kLaserSensorGrids;
      g.laser_grid = Grid2(hinfo.shape, 1);
      g.sensor_grid = Grid2(hinfo.shape, 3);
      UMBRA_RETURN_IF_ERROR(need_sensors(g.sensor_grid.count()));
      if (nl != static_cast<size_t>(g.laser_grid.count()))
        return f.Error("laser_grid_xyz",
                       fmt::format("holds {} points but H has {} laser positions", nl, g.laser_grid.count()));
      break;
    }
    case kTSi: {
      UMBRA_RETURN_IF_ERROR(need_sensors(measurements));
      if (stored_layout)
        g.layout = *stored_layout;
      else if (nl == 1)
        g.layout = ScanLayout::kSensorList;
      else if (AllClose(lasers.xyz, sensors.xyz))
        g.layout = ScanLayout::kConfocalGrid;
      else if (nl == ns)
        g.layout = ScanLayout::kPairList;
      else
        return f.Error("laser_grid_xyz",
                       fmt::format("{} laser points do not pair with {} sensor points", nl, ns));
      g.sensor_grid = {static_cast<int>(ns), 1};
      g.laser_grid = g.layout == ScanLayout::kSensorList ? GridSize{1, 1} : g.sensor_grid;
      break;
    }
    case kTLiSi: {
      // tal's (T, Li, Si): every laser point with every sensor point, both as lists.
      g.layout = ScanLayout::kLaserSensorGrids;
      g.laser_grid = {static_cast<int>(hinfo.shape[1]), 1};
      g.sensor_grid = {static_cast<int>(hinfo.shape[2]), 1};
      UMBRA_RETURN_IF_ERROR(need_sensors(hinfo.shape[2]));
      if (nl != hinfo.shape[1])
        return f.Error("laser_grid_xyz",
                       fmt::format("holds {} points but H has {} laser positions", nl, hinfo.shape[1]));
      break;
    }
  }
  UMBRA_ASSIGN_OR_RETURN(g.sensor_normals, ReadNormals(f, "sensor_grid_normals", sensors.xyz.size()));
  UMBRA_ASSIGN_OR_RETURN(g.laser_normals, ReadNormals(f, "laser_grid_normals", lasers.xyz.size()));
  for (const char* name : {"umbra/geometry/laser_grid", "umbra/geometry/sensor_grid"}) {
    if (!f.Has(name)) continue;
    UMBRA_ASSIGN_OR_RETURN(std::vector<std::int32_t> v, f.Read<std::int32_t>(name));
    if (v.size() != 2) return f.Error(name, "expected [nx, ny]");
    (std::string(name).find("laser") != std::string::npos ? g.laser_grid : g.sensor_grid) =
        GridSize{v[0], v[1]};
  }

  // Time axis: tal stores metres of optical path.
  UMBRA_ASSIGN_OR_RETURN(double delta_t, f.ReadScalar("delta_t"));
  if (!(delta_t > 0) || !std::isfinite(delta_t))
    return f.Error("delta_t", fmt::format("must be positive, got {}", delta_t));
  UMBRA_ASSIGN_OR_RETURN(double t_start, ReadOptionalScalar(f, "t_start", 0.0));
  if (!std::isfinite(t_start)) return f.Error("t_start", "is not finite");
  UMBRA_ASSIGN_OR_RETURN(double legs, ReadOptionalScalar(f, "t_accounts_first_and_last_bounces", 0.0));
  c.time = TimeAxis::FromPath(static_cast<int>(bins), delta_t, t_start, legs != 0.0);
  // Umbra keeps the exact seconds too (metres -> seconds is not bit-exact).
  if (f.Has("umbra/time/bin_width_s")) {
    UMBRA_ASSIGN_OR_RETURN(double w, f.ReadScalar("umbra/time/bin_width_s"));
    UMBRA_ASSIGN_OR_RETURN(double s, f.ReadScalar("umbra/time/start_s"));
    // Only when they still describe the same axis (tal tools may have rewritten delta_t).
    if (std::abs(SecondsToMetres(w) - delta_t) <= 1e-9 * delta_t &&
        std::abs(SecondsToMetres(s) - t_start) <= 1e-9 * std::max(1.0, std::abs(t_start))) {
      c.time.bin_width_s = w;
      c.time.start_s = s;
    }
  }

  // Histograms (time-first on disk).
  std::vector<hsize_t> shape;
  UMBRA_ASSIGN_OR_RETURN(std::vector<float> h, f.Read<float>("H", &shape));
  c.histograms = MeasurementMajor(h, measurements, bins);
  h = {};
  if (f.Has("umbra/raw_counts")) {
    UMBRA_ASSIGN_OR_RETURN(h5::DatasetInfo rinfo, f.Info("umbra/raw_counts"));
    if (rinfo.type_class != H5T_INTEGER)
      return f.Error("umbra/raw_counts", "expected unsigned integer counts");
    if (rinfo.shape != hinfo.shape) return f.Error("umbra/raw_counts", "shape differs from 'H'");
    UMBRA_ASSIGN_OR_RETURN(std::vector<std::int64_t> wide, f.Read<std::int64_t>("umbra/raw_counts"));
    for (std::int64_t v : wide)
      if (v < 0 || v > std::numeric_limits<std::uint32_t>::max())
        return f.Error("umbra/raw_counts", fmt::format("count {} is outside 0..2^32-1", v));
    std::vector<std::uint32_t> raw(wide.begin(), wide.end());
    wide = {};
    c.raw_counts = MeasurementMajor(raw, measurements, bins);
  } else if (hinfo.type_class == H5T_INTEGER) {
    UMBRA_ASSIGN_OR_RETURN(std::vector<std::int64_t> raw, f.Read<std::int64_t>("H"));
    for (std::int64_t v : raw)
      if (v < 0 || v > std::numeric_limits<std::uint32_t>::max())
        return f.Error("H", fmt::format("integer count {} is outside 0..2^32-1", v));
    std::vector<std::uint32_t> r32(raw.begin(), raw.end());
    c.raw_counts = MeasurementMajor(r32, measurements, bins);
  }

  if (f.Has("scene_info")) {
    UMBRA_ASSIGN_OR_RETURN(h5::DatasetInfo sinfo, f.Info("scene_info"));
    if (!sinfo.is_null) {
      UMBRA_ASSIGN_OR_RETURN(c.scene_info, f.ReadString("scene_info"));
      if (f.Has("umbra") && c.scene_info == "{}") c.scene_info.clear();
    }
  }

  // Umbra's additions.
  if (f.Has("umbra/sensor_model")) {
    UMBRA_ASSIGN_OR_RETURN(std::string text, f.ReadString("umbra/sensor_model"));
    nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded()) return f.Error("umbra/sensor_model", "is not valid JSON");
    auto model = SensorModelFromJson(j, path + ": umbra/sensor_model");
    if (!model.ok()) return model.status();
    c.sensor_model = *model;
  }
  if (f.Has("umbra/provenance")) {
    UMBRA_ASSIGN_OR_RETURN(std::string text, f.ReadString("umbra/provenance"));
    c.provenance = nlohmann::json::parse(text, nullptr, false);
    if (c.provenance.is_discarded()) return f.Error("umbra/provenance", "is not valid JSON");
  }
  if (f.Has("umbra/acquisition_order")) {
    UMBRA_ASSIGN_OR_RETURN(c.acquisition_order, f.Read<std::int32_t>("umbra/acquisition_order"));
  }
  if (f.IsGroup("umbra/auxiliary")) {
    UMBRA_ASSIGN_OR_RETURN(std::vector<std::string> names, f.List("umbra/auxiliary"));
    for (const std::string& name : names) {
      AuxiliaryArray a;
      std::vector<hsize_t> s;
      UMBRA_ASSIGN_OR_RETURN(a.values, f.Read<double>("umbra/auxiliary/" + name, &s));
      a.shape.assign(s.begin(), s.end());
      c.auxiliary[name] = std::move(a);
    }
  }
  Status valid = c.Validate();
  if (!valid.ok()) return FormatError(path + ": " + valid.message());
  return c;
}

Status WriteTalCapture(const Capture& c, h5::File& f, bool tal_only) {
  const ScanGeometry& g = c.geometry;
  const auto bins = static_cast<hsize_t>(c.time.bins);
  const auto ns = static_cast<hsize_t>(g.sensor_points.size());
  const auto nl = static_cast<hsize_t>(g.laser_points.size());
  auto grid_dims = [](GridSize s) { return std::vector<hsize_t>{hsize_t(s.nx), hsize_t(s.ny)}; };
  int h_format = kTSxSy;
  std::vector<hsize_t> h_shape = {bins};
  std::vector<hsize_t> sensor_shape, laser_shape;  // without the trailing 3
  switch (g.layout) {
    case ScanLayout::kConfocalGrid:
      sensor_shape = laser_shape = grid_dims(g.sensor_grid);
      break;
    case ScanLayout::kSingleLaserGrid:
      sensor_shape = grid_dims(g.sensor_grid);
      laser_shape = {1, 1};
      break;
    case ScanLayout::kLaserSensorGrids:
      h_format = kTLxLySxSy;
      laser_shape = grid_dims(g.laser_grid);
      sensor_shape = grid_dims(g.sensor_grid);
      break;
    case ScanLayout::kSensorList:
      h_format = kTSi;
      sensor_shape = {ns};
      laser_shape = {1};
      break;
    case ScanLayout::kPairList:
      // A pair list that fills a grid (e.g. two galvos scanning in step) keeps its grid shape.
      if (g.sensor_grid.count() == static_cast<int>(ns) && g.laser_grid == g.sensor_grid && ns > 0) {
        sensor_shape = laser_shape = grid_dims(g.sensor_grid);
      } else {
        h_format = kTSi;
        sensor_shape = {ns};
        laser_shape = {nl};
      }
      break;
  }
  if (h_format == kTLxLySxSy) h_shape.insert(h_shape.end(), laser_shape.begin(), laser_shape.end());
  h_shape.insert(h_shape.end(), sensor_shape.begin(), sensor_shape.end());
  const size_t measurements = static_cast<size_t>(c.num_measurements());

  // Without /umbra the exact counts can only live in H itself, which they can when the histograms are
  // exactly those counts (as float32): the reader then gets both back unchanged.
  const bool counts_in_h = tal_only && c.has_raw_counts() &&
                           std::equal(c.raw_counts.begin(), c.raw_counts.end(), c.histograms.begin(),
                                      [](std::uint32_t n, float h) { return static_cast<float>(n) == h; });
  if (counts_in_h)
    UMBRA_RETURN_IF_ERROR(f.Write("H", h_shape, TimeFirst(c.raw_counts, measurements, bins)));
  else
    UMBRA_RETURN_IF_ERROR(f.Write("H", h_shape, TimeFirst(c.histograms, measurements, bins)));
  UMBRA_RETURN_IF_ERROR(f.WriteEnum("H_format", kHFormatMembers, h_format));
  auto write_points = [&](const std::string& name, const std::vector<Eigen::Vector3d>& pts,
                          std::vector<hsize_t> shape) -> Status {
    std::vector<double> flat;
    flat.reserve(pts.size() * 3);
    for (const auto& p : pts) flat.insert(flat.end(), {p.x(), p.y(), p.z()});
    shape.push_back(3);
    return f.Write(name, shape, flat);
  };
  auto origin = [](const Eigen::Vector3d& o) { return std::vector<double>{o.x(), o.y(), o.z()}; };
  UMBRA_RETURN_IF_ERROR(f.Write("sensor_xyz", {3}, origin(g.sensor_origin)));
  UMBRA_RETURN_IF_ERROR(write_points("sensor_grid_xyz", g.sensor_points, sensor_shape));
  UMBRA_RETURN_IF_ERROR(write_points("sensor_grid_normals", g.sensor_normals, sensor_shape));
  UMBRA_RETURN_IF_ERROR(
      f.WriteEnum("sensor_grid_format", kGridFormatMembers, sensor_shape.size() == 2 ? kXY3 : kN3));
  UMBRA_RETURN_IF_ERROR(f.Write("laser_xyz", {3}, origin(g.laser_origin)));
  UMBRA_RETURN_IF_ERROR(write_points("laser_grid_xyz", g.laser_points, laser_shape));
  UMBRA_RETURN_IF_ERROR(write_points("laser_grid_normals", g.laser_normals, laser_shape));
  UMBRA_RETURN_IF_ERROR(
      f.WriteEnum("laser_grid_format", kGridFormatMembers, laser_shape.size() == 2 ? kXY3 : kN3));
  UMBRA_RETURN_IF_ERROR(f.WriteScalar("delta_t", c.time.bin_width_m()));
  UMBRA_RETURN_IF_ERROR(f.WriteScalar("t_start", c.time.path_start_m()));
  UMBRA_RETURN_IF_ERROR(f.WriteBool("t_accounts_first_and_last_bounces", c.time.includes_wall_legs));
  UMBRA_RETURN_IF_ERROR(f.WriteString("scene_info", c.scene_info.empty() ? "{}" : c.scene_info));
  if (tal_only) return Status::Ok();

  UMBRA_RETURN_IF_ERROR(f.WriteString("umbra/format_version", CaptureFormatVersion()));
  UMBRA_RETURN_IF_ERROR(f.WriteScalar("umbra/time/bin_width_s", c.time.bin_width_s));
  UMBRA_RETURN_IF_ERROR(f.WriteScalar("umbra/time/start_s", c.time.start_s));
  UMBRA_RETURN_IF_ERROR(f.WriteString("umbra/geometry/layout", ScanLayoutName(g.layout)));
  UMBRA_RETURN_IF_ERROR(
      f.Write("umbra/geometry/laser_grid", {2}, std::vector<std::int32_t>{g.laser_grid.nx, g.laser_grid.ny}));
  UMBRA_RETURN_IF_ERROR(f.Write("umbra/geometry/sensor_grid", {2},
                                std::vector<std::int32_t>{g.sensor_grid.nx, g.sensor_grid.ny}));
  if (c.has_raw_counts())
    UMBRA_RETURN_IF_ERROR(f.Write("umbra/raw_counts", h_shape, TimeFirst(c.raw_counts, measurements, bins)));
  if (c.sensor_model)
    UMBRA_RETURN_IF_ERROR(f.WriteString("umbra/sensor_model", SensorModelToJson(*c.sensor_model).dump()));
  UMBRA_RETURN_IF_ERROR(f.WriteString("umbra/provenance", c.provenance.dump()));
  if (!c.acquisition_order.empty())
    UMBRA_RETURN_IF_ERROR(
        f.Write("umbra/acquisition_order", {hsize_t(c.acquisition_order.size())}, c.acquisition_order));
  for (const auto& [name, a] : c.auxiliary) {
    std::vector<hsize_t> shape(a.shape.begin(), a.shape.end());
    size_t n = 1;
    for (size_t d : a.shape) n *= d;
    if (n != a.values.size())
      return InvalidArgumentError(fmt::format("{}: auxiliary array '{}' has {} values for shape of {}",
                                              f.path(), name, a.values.size(), n));
    UMBRA_RETURN_IF_ERROR(f.Write("umbra/auxiliary/" + name, shape, a.values));
  }
  return Status::Ok();
}

}  // namespace umbra::internal
