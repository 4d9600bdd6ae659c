// umbra.Capture, umbra.read_capture: a capture's arrays in tal's layout (tal/io/capture_data.py). H and
// raw_counts are views of the capture's own memory (the histograms are measurement-major, so tal's
// time-first H is a strided view, no copy).
#include <fmt/format.h>
#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <memory>

#include "core/capture_io.h"
#include "core/capture_summary.h"
#include "core/tal_layout.h"
#include "python/bindings.h"
#include "python/convert.h"

namespace umbra::python {
namespace {

using CapturePtr = std::shared_ptr<Capture>;

// Time-first view (T, *dims) of measurement-major data (m * T + t); dims in C order give m.
template <typename T>
py::array_t<T> TimeFirstView(std::vector<T>& data, int bins, const std::vector<py::ssize_t>& dims,
                             py::handle owner) {
  std::vector<py::ssize_t> shape{bins}, strides{static_cast<py::ssize_t>(sizeof(T))};
  shape.insert(shape.end(), dims.begin(), dims.end());
  std::vector<py::ssize_t> tail(dims.size());
  py::ssize_t stride = static_cast<py::ssize_t>(sizeof(T)) * bins;
  for (size_t i = dims.size(); i-- > 0;) {
    tail[i] = stride;
    stride *= dims[i];
  }
  strides.insert(strides.end(), tail.begin(), tail.end());
  return py::array_t<T>(shape, strides, data.data(), owner);
}

// tal's layout rules (core/tal_layout.h) for arrays given in memory: H's rank gives its H_format.
ScanGeometry GeometryFromArrays(const std::vector<py::ssize_t>& h_shape, py::handle sensor_xyz,
                                py::handle laser_xyz) {
  const auto error = [](const std::string& array, const std::string& problem) {
    return InvalidArgumentError(array + ": " + problem);
  };
  return ValueOrThrow(GeometryFromTal(TalHFormatOfRank(h_shape.size()),
                                      std::vector<size_t>(h_shape.begin() + 1, h_shape.end()),
                                      PointsFromArray(sensor_xyz, "sensor_grid_xyz"),
                                      PointsFromArray(laser_xyz, "laser_grid_xyz"), std::nullopt, error));
}

// tal's array shapes of a capture (what the native file holds): H is (T, *h_dims), the grids
// sensor_shape + (3,) and laser_shape + (3,).
struct ArrayShapes {
  std::vector<py::ssize_t> h_dims, sensor_shape, laser_shape;
};
ArrayShapes TalShapeOf(const Capture& c) {
  const TalShape s = umbra::TalShapeOf(c.geometry);
  auto dims = [](const std::vector<size_t>& d) { return std::vector<py::ssize_t>(d.begin(), d.end()); };
  return {dims(s.h_dims), dims(s.sensor_shape), dims(s.laser_shape)};
}

std::vector<Eigen::Vector3d> Normals(py::handle array, const std::string& what, size_t count) {
  std::vector<Eigen::Vector3d> n = PointsFromArray(array, what);
  if (n.size() != count)
    throw UmbraError(fmt::format("{}: holds {} normals for {} points", what, n.size(), count));
  for (auto& v : n) {
    if (!(v.norm() > 0)) throw UmbraError(fmt::format("{}: holds a zero normal", what));
    v.normalize();
  }
  return n;
}

// Time-first (T, M) numbers -> measurement-major.
template <typename T>
std::vector<T> MeasurementMajor(const T* time_first, size_t measurements, size_t bins) {
  std::vector<T> out(measurements * bins);
  for (size_t t = 0; t < bins; ++t)
    for (size_t m = 0; m < measurements; ++m) out[m * bins + t] = time_first[t * measurements + m];
  return out;
}

std::vector<std::uint32_t> CountsFromArray(py::handle object, const std::vector<py::ssize_t>& h_shape,
                                           const char* what) {
  auto a = py::array::ensure(object);
  if (!a || (a.dtype().kind() != 'i' && a.dtype().kind() != 'u'))
    throw UmbraError(fmt::format("{}: expected integer counts", what));
  if (std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()) != h_shape)
    throw UmbraError(fmt::format("{}: shape differs from H", what));
  auto wide = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  const std::int64_t* p = wide.data();
  std::vector<std::uint32_t> counts(static_cast<size_t>(wide.size()));
  for (size_t i = 0; i < counts.size(); ++i) {
    if (p[i] < 0 || p[i] > std::numeric_limits<std::uint32_t>::max())
      throw UmbraError(fmt::format("{}: integer count {} is outside 0..2^32-1", what, p[i]));
    counts[i] = static_cast<std::uint32_t>(p[i]);
  }
  return MeasurementMajor(counts.data(), counts.size() / h_shape[0], h_shape[0]);
}

CapturePtr FromArrays(py::array H, py::object sensor_grid_xyz, py::object laser_grid_xyz, double delta_t,
                      double t_start, bool t_accounts_first_and_last_bounces, py::object sensor_grid_normals,
                      py::object laser_grid_normals, py::object sensor_xyz, py::object laser_xyz,
                      py::object raw_counts, py::object sensor_model, std::string scene_info,
                      py::object provenance, py::object auxiliary) {
  std::vector<py::ssize_t> shape(H.shape(), H.shape() + H.ndim());
  for (py::ssize_t d : shape)
    if (d <= 0) throw UmbraError("H: has an empty dimension");
  if (H.ndim() < 2) throw UmbraError(fmt::format("H: expected rank 2, 3 or 5, got rank {}", H.ndim()));
  if (!(delta_t > 0) || !std::isfinite(delta_t))
    throw UmbraError(fmt::format("delta_t: must be positive, got {}", delta_t));
  if (!std::isfinite(t_start)) throw UmbraError("t_start: is not finite");
  auto c = std::make_shared<Capture>();
  c->geometry = GeometryFromArrays(shape, sensor_grid_xyz, laser_grid_xyz);
  ScanGeometry& g = c->geometry;
  if (!sensor_grid_normals.is_none())
    g.sensor_normals = Normals(sensor_grid_normals, "sensor_grid_normals", g.sensor_points.size());
  if (!laser_grid_normals.is_none())
    g.laser_normals = Normals(laser_grid_normals, "laser_grid_normals", g.laser_points.size());
  if (!sensor_xyz.is_none()) g.sensor_origin = Vector3FromPython(sensor_xyz, "sensor_xyz");
  if (!laser_xyz.is_none()) g.laser_origin = Vector3FromPython(laser_xyz, "laser_xyz");
  const size_t bins = shape[0], measurements = H.size() / bins;
  c->time = TimeAxis::FromPath(static_cast<int>(bins), delta_t, t_start, t_accounts_first_and_last_bounces);
  auto h = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(H);
  if (!h) throw UmbraError("H: expected numbers");
  c->histograms = MeasurementMajor(h.data(), measurements, bins);
  if (!raw_counts.is_none())
    c->raw_counts = CountsFromArray(raw_counts, shape, "raw_counts");
  else if (H.dtype().kind() == 'i' || H.dtype().kind() == 'u')
    c->raw_counts = CountsFromArray(H, shape, "H");  // integer H: the exact counts, as tal's reader
  if (!sensor_model.is_none())
    c->sensor_model = ValueOrThrow(SensorModelFromJson(PythonToJson(sensor_model), "sensor_model"));
  c->scene_info = std::move(scene_info);
  if (!provenance.is_none()) c->provenance = PythonToJson(provenance);
  if (!auxiliary.is_none())
    for (auto [key, value] : auxiliary.cast<py::dict>()) {
      const auto name = py::str(key).cast<std::string>();
      auto v = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
      if (!v) throw UmbraError(fmt::format("auxiliary '{}': expected numbers", name));
      AuxiliaryArray a;
      a.shape.assign(v.shape(), v.shape() + v.ndim());
      a.values.assign(v.data(), v.data() + v.size());
      c->auxiliary[name] = std::move(a);
    }
  ThrowIfError(c->Validate());
  return c;
}

}  // namespace

void BindCapture(py::module_& m) {
  py::class_<Capture, CapturePtr>(m, "Capture",
                                  "One NLOS measurement set; arrays in tal's layout (DESIGN.md section 3)")
      .def_static(
          "from_arrays", &FromArrays, py::kw_only(), py::arg("H"), py::arg("sensor_grid_xyz"),
          py::arg("laser_grid_xyz"), py::arg("delta_t"), py::arg("t_start") = 0.0,
          py::arg("t_accounts_first_and_last_bounces") = false, py::arg("sensor_grid_normals") = py::none(),
          py::arg("laser_grid_normals") = py::none(), py::arg("sensor_xyz") = py::none(),
          py::arg("laser_xyz") = py::none(), py::arg("raw_counts") = py::none(),
          py::arg("sensor_model") = py::none(), py::arg("scene_info") = "",
          py::arg("provenance") = py::none(), py::arg("auxiliary") = py::none(),
          "A capture from numpy arrays in tal's layout: H (T, Sx, Sy), (T, Si) or (T, Lx, Ly, Sx, Sy); "
          "delta_t and t_start in metres of optical path. Integer H (or raw_counts) are exact counts.")
      .def(
          "write",
          [](const Capture& c, const std::string& path, bool tal_only) {
            py::gil_scoped_release release;
            ThrowIfError(WriteCapture(c, path, WriteCaptureOptions{tal_only}));
          },
          py::arg("path"), py::kw_only(), py::arg("tal_only") = false,
          "Writes the native HDF5 file (atomic), which tal's reader opens; tal_only: without Umbra's "
          "attributes")
      .def_property_readonly(
          "H",
          [](py::object self) {
            auto& c = self.cast<Capture&>();
            return TimeFirstView(c.histograms, c.time.bins, TalShapeOf(c).h_dims, self);
          },
          "float32 histograms in tal's layout; a writable view of the capture's memory")
      .def_property_readonly(
          "raw_counts",
          [](py::object self) -> py::object {
            auto& c = self.cast<Capture&>();
            if (!c.has_raw_counts()) return py::none();
            return TimeFirstView(c.raw_counts, c.time.bins, TalShapeOf(c).h_dims, self);
          },
          "uint32 exact counts in H's layout, or None when the capture holds expected values")
      .def_property_readonly(
          "delta_t", [](const Capture& c) { return c.time.bin_width_m(); },
          "bin width in metres of optical path (tal)")
      .def_property_readonly(
          "t_start", [](const Capture& c) { return c.time.path_start_m(); },
          "optical path of bin 0's left edge in metres (tal)")
      .def_property_readonly("bin_width_s", [](const Capture& c) { return c.time.bin_width_s; })
      .def_property_readonly("t_start_s", [](const Capture& c) { return c.time.start_s; })
      .def_property_readonly("t_accounts_first_and_last_bounces",
                             [](const Capture& c) { return c.time.includes_wall_legs; })
      .def_property_readonly("bins", [](const Capture& c) { return c.time.bins; })
      .def_property_readonly("num_measurements", &Capture::num_measurements)
      .def_property_readonly("layout", [](const Capture& c) { return ScanLayoutName(c.geometry.layout); })
      .def_property_readonly("is_confocal", [](const Capture& c) { return c.geometry.is_confocal(); })
      .def_property_readonly("sensor_grid_xyz",
                             [](const Capture& c) {
                               return PointsToArray(c.geometry.sensor_points, TalShapeOf(c).sensor_shape);
                             })
      .def_property_readonly(
          "laser_grid_xyz",
          [](const Capture& c) { return PointsToArray(c.geometry.laser_points, TalShapeOf(c).laser_shape); })
      .def_property_readonly("sensor_grid_normals",
                             [](const Capture& c) {
                               return PointsToArray(c.geometry.sensor_normals, TalShapeOf(c).sensor_shape);
                             })
      .def_property_readonly(
          "laser_grid_normals",
          [](const Capture& c) { return PointsToArray(c.geometry.laser_normals, TalShapeOf(c).laser_shape); })
      .def_property_readonly("sensor_xyz",
                             [](const Capture& c) { return PointsToArray({c.geometry.sensor_origin}, {}); })
      .def_property_readonly("laser_xyz",
                             [](const Capture& c) { return PointsToArray({c.geometry.laser_origin}, {}); })
      .def_property(
          "sensor_model",
          [](const Capture& c) -> py::object {
            return c.sensor_model ? JsonToPython(SensorModelToJson(*c.sensor_model)) : py::none();
          },
          [](Capture& c, py::object model) {
            if (model.is_none())
              c.sensor_model.reset();
            else
              c.sensor_model = ValueOrThrow(SensorModelFromJson(PythonToJson(model), "sensor_model"));
          },
          "dict with the keys of DESIGN.md section 6, or None")
      .def_readwrite("scene_info", &Capture::scene_info, "YAML text (tal's scene_info)")
      .def_property(
          "provenance", [](const Capture& c) { return JsonToPython(c.provenance); },
          [](Capture& c, py::object p) { c.provenance = PythonToJson(p); })
      .def_property_readonly(
          "acquisition_order",
          [](const Capture& c) {
            py::array_t<std::int32_t> a(static_cast<py::ssize_t>(c.acquisition_order.size()));
            std::copy(c.acquisition_order.begin(), c.acquisition_order.end(), a.mutable_data());
            return a;
          })
      .def_property_readonly(
          "auxiliary",
          [](const Capture& c) {
            py::dict d;
            for (const auto& [name, a] : c.auxiliary) {
              py::array_t<double> v(std::vector<py::ssize_t>(a.shape.begin(), a.shape.end()));
              std::copy(a.values.begin(), a.values.end(), v.mutable_data());
              d[py::str(name)] = v;
            }
            return d;
          },
          "named arrays carried along (e.g. galvo voltages per point), float64 copies")
      .def(
          "summary", [](const Capture& c) { return JsonToPython(SummarizeCapture(c)); },
          "what `umbra info --json` prints about the capture")
      .def("__repr__", [](const Capture& c) {
        return fmt::format("<umbra.Capture {} {} measurements x {} bins, delta_t {:g} m>",
                           ScanLayoutName(c.geometry.layout), c.num_measurements(), c.time.bins,
                           c.time.bin_width_m());
      });

  m.def(
      "read_capture",
      [](const std::string& path, double bin_width_ps, const std::string& length_unit) {
        CaptureReadOptions options;
        options.bin_width_ps = bin_width_ps;
        options.length_unit = length_unit;
        ThrowIfError(options.Validate());
        py::gil_scoped_release release;
        return std::make_shared<Capture>(ValueOrThrow(ReadCapture(path, options)));
      },
      py::arg("path"), py::kw_only(), py::arg("bin_width_ps") = 0.0, py::arg("length_unit") = "",
      "Reads any capture Umbra reads: native/tal HDF5, Zaragoza, LCT .mat, phasor .mat, galvo folder");
  m.def(
      "detect_format",
      [](const std::string& path) {
        py::gil_scoped_release release;
        return ValueOrThrow(DetectCaptureFormat(path));
      },
      py::arg("path"));
}

}  // namespace umbra::python
