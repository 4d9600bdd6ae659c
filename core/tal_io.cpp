// The native capture file: the tal layout (github.com/diegoroyo/tal, tal/io/capture_data.py), tal's
// top-level datasets only, with Umbra's own data in root attributes (umbra_metadata.cpp). See
// docs/formats.md for every dataset.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/internal/capture_readers.h"
#include "core/internal/umbra_metadata.h"
#include "core/tal_layout.h"
#include "core/units.h"

namespace umbra::internal {

namespace {

// tal.enums.HFormat and tal.enums.GridFormat: names and values exactly as tal defines them.
enum TalGridFormat { kN3 = 1, kXY3 = 2 };
const std::vector<std::pair<std::string, int>> kHFormatMembers = {
    {"UNKNOWN", 0}, {"T_Sx_Sy", 1}, {"T_Lx_Ly_Sx_Sy", 2}, {"T_Si", 3}, {"T_Li_Si", 4}};
const std::vector<std::pair<std::string, int>> kGridFormatMembers = {
    {"UNKNOWN", 0}, {"N_3", 1}, {"X_Y_3", 2}};

const char* HFormatName(TalHFormat f) {
  for (const auto& [name, value] : kHFormatMembers)
    if (value == static_cast<int>(f)) return name.c_str();
  return "invalid";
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

Result<TalHFormat> ReadHFormat(const h5::File& f, size_t rank) {
  if (!f.Has("H_format")) {
    const TalHFormat inferred = TalHFormatOfRank(rank);
    if (inferred == TalHFormat::kUnknown) return f.Error("H", fmt::format("rank {} without H_format", rank));
    return inferred;
  }
  UMBRA_ASSIGN_OR_RETURN(double v, f.ReadScalar("H_format"));
  // Range first: casting a NaN or huge double to int is undefined.
  TalHFormat format = TalHFormat::kUnknown;
  if (v >= 0 && v <= static_cast<int>(TalHFormat::kTLiSi) && v == std::floor(v))
    format = static_cast<TalHFormat>(static_cast<int>(v));
  if (TalHRank(format) < 0) return f.Error("H_format", fmt::format("unsupported value {}", v));
  if (rank != static_cast<size_t>(TalHRank(format)))
    return f.Error("H", fmt::format("H_format {} needs rank {}, got rank {}", HFormatName(format),
                                    TalHRank(format), rank));
  return format;
}

}  // namespace

Result<Capture> ReadTalCapture(const h5::File& f) {
  const std::string& path = f.path();
  UMBRA_ASSIGN_OR_RETURN(h5::DatasetInfo hinfo, f.Info("H"));
  if (hinfo.is_null) return f.Error("H", "is empty");
  if (hinfo.type_class != H5T_FLOAT && hinfo.type_class != H5T_INTEGER)
    return f.Error("H", "expected numbers (float or integer histograms)");
  UMBRA_ASSIGN_OR_RETURN(TalHFormat h_format, ReadHFormat(f, hinfo.shape.size()));
  for (hsize_t d : hinfo.shape)
    if (d == 0) return f.Error("H", "has an empty dimension");
  const size_t bins = hinfo.shape[0];
  size_t measurements = 1;
  for (size_t i = 1; i < hinfo.shape.size(); ++i) measurements *= hinfo.shape[i];
  if (bins > static_cast<size_t>(std::numeric_limits<int>::max()))
    return f.Error("H", "has too many time bins");

  // Umbra's own part: format 2 (root attributes), format 1 (/umbra group), or none (a file tal wrote).
  const bool native = f.HasAttribute("/", kUmbraAttribute), legacy = !native && f.IsGroup("umbra");
  UmbraMetadata meta;
  if (native) {
    UMBRA_ASSIGN_OR_RETURN(meta, ReadUmbraAttributes(f, hinfo.shape));
  }
  if (legacy) {
    UMBRA_ASSIGN_OR_RETURN(meta, ReadLegacyUmbraGroup(f, hinfo.shape));
  }

  // Geometry.
  UMBRA_ASSIGN_OR_RETURN(Points sensors, ReadPoints(f, "sensor_grid_xyz"));
  UMBRA_ASSIGN_OR_RETURN(Points lasers, ReadPoints(f, "laser_grid_xyz"));
  Capture c;
  const auto error = [&](const std::string& name, const std::string& problem) {
    return f.Error(name, problem);
  };
  UMBRA_ASSIGN_OR_RETURN(
      c.geometry, GeometryFromTal(h_format, std::vector<size_t>(hinfo.shape.begin() + 1, hinfo.shape.end()),
                                  sensors.xyz, lasers.xyz, meta.layout, error));
  ScanGeometry& g = c.geometry;
  UMBRA_ASSIGN_OR_RETURN(g.sensor_origin, ReadOrigin(f, "sensor_xyz"));
  UMBRA_ASSIGN_OR_RETURN(g.laser_origin, ReadOrigin(f, "laser_xyz"));
  UMBRA_ASSIGN_OR_RETURN(g.sensor_normals, ReadNormals(f, "sensor_grid_normals", sensors.xyz.size()));
  UMBRA_ASSIGN_OR_RETURN(g.laser_normals, ReadNormals(f, "laser_grid_normals", lasers.xyz.size()));
  if (meta.laser_grid) g.laser_grid = *meta.laser_grid;
  if (meta.sensor_grid) g.sensor_grid = *meta.sensor_grid;

  // Time axis: tal stores metres of optical path.
  UMBRA_ASSIGN_OR_RETURN(double delta_t, f.ReadScalar("delta_t"));
  if (!(delta_t > 0) || !std::isfinite(delta_t))
    return f.Error("delta_t", fmt::format("must be positive, got {}", delta_t));
  UMBRA_ASSIGN_OR_RETURN(double t_start, ReadOptionalScalar(f, "t_start", 0.0));
  if (!std::isfinite(t_start)) return f.Error("t_start", "is not finite");
  UMBRA_ASSIGN_OR_RETURN(double legs, ReadOptionalScalar(f, "t_accounts_first_and_last_bounces", 0.0));
  c.time = TimeAxis::FromPath(static_cast<int>(bins), delta_t, t_start, legs != 0.0);
  // Umbra keeps the exact seconds too (metres -> seconds is not bit-exact), used only while they still
  // describe the same axis (tal tools may have rewritten delta_t).
  if (meta.bin_width_s && meta.start_s) {
    const double w = *meta.bin_width_s, s = *meta.start_s;
    if (std::abs(SecondsToMetres(w) - delta_t) <= 1e-9 * delta_t &&
        std::abs(SecondsToMetres(s) - t_start) <= 1e-9 * std::max(1.0, std::abs(t_start))) {
      c.time.bin_width_s = w;
      c.time.start_s = s;
    }
  }

  // Histograms (time-first on disk): integer H are the exact counts (tal's reader keeps them integer).
  if (hinfo.type_class == H5T_INTEGER && meta.raw_counts.empty()) {
    UMBRA_ASSIGN_OR_RETURN(std::vector<std::int64_t> wide, f.Read<std::int64_t>("H"));
    UMBRA_ASSIGN_OR_RETURN(std::vector<std::uint32_t> counts,
                           CountsFromIntegers(f, path + ": dataset 'H': integer", wide));
    wide = {};
    c.raw_counts = MeasurementMajor(counts, measurements, bins);
    c.HistogramsFromRawCounts();
  } else {
    UMBRA_ASSIGN_OR_RETURN(std::vector<float> h, f.Read<float>("H"));
    c.histograms = MeasurementMajor(h, measurements, bins);
    if (!meta.raw_counts.empty()) c.raw_counts = MeasurementMajor(meta.raw_counts, measurements, bins);
  }

  if (f.Has("scene_info")) {
    UMBRA_ASSIGN_OR_RETURN(h5::DatasetInfo sinfo, f.Info("scene_info"));
    if (!sinfo.is_null) {
      UMBRA_ASSIGN_OR_RETURN(c.scene_info, f.ReadString("scene_info"));
      if ((native || legacy) && c.scene_info == "{}") c.scene_info.clear();  // the writer's empty mapping
    }
  }
  c.sensor_model = std::move(meta.sensor_model);
  c.provenance = std::move(meta.provenance);
  c.acquisition_order = std::move(meta.acquisition_order);
  c.auxiliary = std::move(meta.auxiliary);
  Status valid = c.Validate();
  if (!valid.ok()) return FormatError(path + ": " + valid.message());
  return c;
}

Status WriteTalCapture(const Capture& c, h5::File& f, bool tal_only) {
  const ScanGeometry& g = c.geometry;
  const TalShape shape = TalShapeOf(g);
  const auto bins = static_cast<hsize_t>(c.time.bins);
  auto dims = [](const std::vector<size_t>& d) { return std::vector<hsize_t>(d.begin(), d.end()); };
  std::vector<hsize_t> h_shape = {bins};
  h_shape.insert(h_shape.end(), shape.h_dims.begin(), shape.h_dims.end());
  const size_t measurements = static_cast<size_t>(c.num_measurements());

  // H once: the exact counts as uint32 where the histograms are exactly those counts (the reader gets both
  // back), else the float32 histograms (the raw counts, where they differ, go to an attribute).
  const bool counts_in_h =
      c.has_raw_counts() && std::equal(c.raw_counts.begin(), c.raw_counts.end(), c.histograms.begin(),
                                       [](std::uint32_t n, float h) { return static_cast<float>(n) == h; });
  if (counts_in_h)
    UMBRA_RETURN_IF_ERROR(f.WriteCompressed("H", h_shape, TimeFirst(c.raw_counts, measurements, bins)));
  else
    UMBRA_RETURN_IF_ERROR(f.WriteCompressed("H", h_shape, TimeFirst(c.histograms, measurements, bins)));
  UMBRA_RETURN_IF_ERROR(f.WriteEnum("H_format", kHFormatMembers, static_cast<int>(shape.h_format)));
  auto write_points = [&](const std::string& name, const std::vector<Eigen::Vector3d>& pts,
                          const std::vector<size_t>& grid) -> Status {
    std::vector<double> flat;
    flat.reserve(pts.size() * 3);
    for (const auto& p : pts) flat.insert(flat.end(), {p.x(), p.y(), p.z()});
    std::vector<hsize_t> s = dims(grid);
    s.push_back(3);
    return f.Write(name, s, flat);
  };
  auto origin = [](const Eigen::Vector3d& o) { return std::vector<double>{o.x(), o.y(), o.z()}; };
  UMBRA_RETURN_IF_ERROR(f.Write("sensor_xyz", {3}, origin(g.sensor_origin)));
  UMBRA_RETURN_IF_ERROR(write_points("sensor_grid_xyz", g.sensor_points, shape.sensor_shape));
  UMBRA_RETURN_IF_ERROR(write_points("sensor_grid_normals", g.sensor_normals, shape.sensor_shape));
  UMBRA_RETURN_IF_ERROR(
      f.WriteEnum("sensor_grid_format", kGridFormatMembers, shape.sensor_shape.size() == 2 ? kXY3 : kN3));
  UMBRA_RETURN_IF_ERROR(f.Write("laser_xyz", {3}, origin(g.laser_origin)));
  UMBRA_RETURN_IF_ERROR(write_points("laser_grid_xyz", g.laser_points, shape.laser_shape));
  UMBRA_RETURN_IF_ERROR(write_points("laser_grid_normals", g.laser_normals, shape.laser_shape));
  UMBRA_RETURN_IF_ERROR(
      f.WriteEnum("laser_grid_format", kGridFormatMembers, shape.laser_shape.size() == 2 ? kXY3 : kN3));
  UMBRA_RETURN_IF_ERROR(f.WriteScalar("delta_t", c.time.bin_width_m()));
  UMBRA_RETURN_IF_ERROR(f.WriteScalar("t_start", c.time.path_start_m()));
  UMBRA_RETURN_IF_ERROR(f.WriteBool("t_accounts_first_and_last_bounces", c.time.includes_wall_legs));
  UMBRA_RETURN_IF_ERROR(f.WriteString("scene_info", c.scene_info.empty() ? "{}" : c.scene_info));
  if (tal_only) return Status::Ok();
  return WriteUmbraAttributes(c, h_shape, c.has_raw_counts() && !counts_in_h, f);
}

}  // namespace umbra::internal
