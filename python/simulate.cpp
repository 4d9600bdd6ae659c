// umbra.simulate and umbra.scene_mesh: sim::SimulateCapture (the pipeline `umbra simulate` runs) with the
// CLI's options as keyword arguments (metres and picoseconds as there).
#include <fmt/format.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>

#include "core/mesh_io.h"
#include "core/units.h"
#include "python/bindings.h"
#include "python/convert.h"
#include "sim/simulate_capture.h"

namespace umbra::python {
namespace {

BrdfModel BrdfFromName(const std::string& name) {
  for (BrdfModel b : {BrdfModel::kLambertian, BrdfModel::kBlinnPhong, BrdfModel::kGgx})
    if (name == BrdfModelName(b)) return b;
  throw UmbraError(fmt::format("brdf '{}': expected lambertian, blinn_phong or ggx", name));
}

GridSize GridFromPython(const std::pair<int, int>& grid, const char* what) {
  if (grid.first <= 0 || grid.second <= 0)
    throw UmbraError(fmt::format("{} ({}, {}): expected positive N and M", what, grid.first, grid.second));
  return GridSize{grid.first, grid.second};
}

sim::SceneOptions SceneOptionsFrom(double depth, double scene_size, double tilt, py::handle offset,
                                   std::optional<double> albedo, const std::string& brdf, double specular,
                                   double shininess, double roughness) {
  sim::SceneOptions o;
  o.depth_m = depth;
  o.size_m = scene_size;
  o.tilt_deg = tilt;
  o.offset = Vector3FromPython(offset, "offset");
  if (albedo) {
    o.albedo = *albedo;
    o.override_file_albedo = true;
  }
  o.material.brdf = BrdfFromName(brdf);
  o.material.specular = specular;
  o.material.shininess = shininess;
  o.material.roughness = roughness;
  return o;
}

}  // namespace

void BindSimulate(py::module_& m) {
  m.def(
      "simulate",
      [](const std::string& scene, std::pair<int, int> grid, double wall_size, int bins, double bin_width_ps,
         double t_start_ps, bool confocal, std::optional<std::pair<int, int>> laser_grid,
         bool include_wall_legs, py::object laser_origin, py::object sensor_origin, py::object sensor,
         double photons, std::uint64_t seed, bool noiseless, double depth, double scene_size, double tilt,
         py::object offset, std::optional<double> albedo, const std::string& brdf, double specular,
         double shininess, double roughness, bool visibility, int bounces, std::int64_t samples) {
        sim::SimulateOptions o;
        o.scene = scene;
        o.scene_options =
            SceneOptionsFrom(depth, scene_size, tilt, offset, albedo, brdf, specular, shininess, roughness);
        o.grid = GridFromPython(grid, "grid");
        if (laser_grid) o.laser_grid = GridFromPython(*laser_grid, "laser_grid");
        if (!confocal && !laser_grid) throw UmbraError("simulate: confocal=False needs laser_grid=(N, M)");
        o.wall_size_m = wall_size;
        o.time = TimeAxis{bins, PicosecondsToSeconds(bin_width_ps), PicosecondsToSeconds(t_start_ps),
                          include_wall_legs};
        o.laser_origin = Vector3FromPython(laser_origin, "laser_origin");
        o.sensor_origin = Vector3FromPython(sensor_origin, "sensor_origin");
        if (py::isinstance<py::str>(sensor)) {
          o.sensor_model_file = sensor.cast<std::string>();
          o.sensor = ValueOrThrow(ReadSensorModelFile(o.sensor_model_file));
        } else if (!sensor.is_none()) {
          o.sensor = ValueOrThrow(SensorModelFromJson(PythonToJson(sensor), "sensor"));
        }
        o.photons = photons;
        o.seed = seed;
        o.noiseless = noiseless;
        o.visibility = visibility;
        o.bounces = bounces;
        o.samples = samples;
        py::gil_scoped_release release;
        return std::make_shared<Capture>(ValueOrThrow(sim::SimulateCapture(o)));
      },
      py::arg("scene"), py::kw_only(), py::arg("grid") = std::pair<int, int>{32, 32},
      py::arg("wall_size") = 1.0, py::arg("bins") = 512, py::arg("bin_width_ps") = 16.0,
      py::arg("t_start_ps") = 0.0, py::arg("confocal") = true, py::arg("laser_grid") = py::none(),
      py::arg("include_wall_legs") = false, py::arg("laser_origin") = py::make_tuple(0.0, 0.0, -1.0),
      py::arg("sensor_origin") = py::make_tuple(0.0, 0.0, -1.0), py::arg("sensor") = py::none(),
      py::arg("photons") = 1e5, py::arg("seed") = 0, py::arg("noiseless") = false, py::arg("depth") = 0.5,
      py::arg("scene_size") = 0.5, py::arg("tilt") = 0.0, py::arg("offset") = py::make_tuple(0.0, 0.0, 0.0),
      py::arg("albedo") = py::none(), py::arg("brdf") = "lambertian", py::arg("specular") = 0.0,
      py::arg("shininess") = 50.0, py::arg("roughness") = 0.3, py::arg("visibility") = false,
      py::arg("bounces") = 3, py::arg("samples") = std::int64_t{1} << 20,
      "Renders a capture of a hidden scene (`umbra simulate`): scene 'builtin:NAME' or a PLY/OBJ path; "
      "laser_grid=(N, M) for a non-confocal scan; sensor: a sensor model dict or a JSON file path.");

  m.def(
      "scene_mesh",
      [](const std::string& scene, double depth, double scene_size, double tilt, py::object offset,
         std::optional<double> albedo) {
        const sim::SceneOptions o =
            SceneOptionsFrom(depth, scene_size, tilt, offset, albedo, "lambertian", 0.0, 50.0, 0.3);
        py::gil_scoped_release release;
        return std::make_shared<Mesh>(ValueOrThrow(sim::MakeScene(scene, o)));
      },
      py::arg("scene"), py::kw_only(), py::arg("depth") = 0.5, py::arg("scene_size") = 0.5,
      py::arg("tilt") = 0.0, py::arg("offset") = py::make_tuple(0.0, 0.0, 0.0),
      py::arg("albedo") = py::none(),
      "The placed scene simulate() renders (wall coordinates): the ground truth for evaluate()");
  m.def("builtin_scenes", &sim::BuiltinSceneNames);
}

}  // namespace umbra::python
