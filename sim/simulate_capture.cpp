#include "sim/simulate_capture.h"

#include <fmt/format.h>

#include <sstream>

#include "core/units.h"
#include "core/version.h"
#include "sim/path_tracer.h"
#include "sim/transient_renderer.h"

namespace umbra::sim {

Status SimulateOptions::Validate() const {
  if (scene.empty()) return InvalidArgumentError("simulate: scene: empty (builtin:NAME or a mesh file)");
  if (grid.nx <= 0 || grid.ny <= 0) return InvalidArgumentError("simulate: grid: expected positive N and M");
  if (laser_grid && (laser_grid->nx <= 0 || laser_grid->ny <= 0))
    return InvalidArgumentError("simulate: laser_grid: expected positive N and M");
  if (!(wall_size_m > 0.0)) return InvalidArgumentError("simulate: wall_size must be positive");
  if (time.bins <= 0) return InvalidArgumentError("simulate: bins must be positive");
  if (!(time.bin_width_s > 0.0)) return InvalidArgumentError("simulate: bin width must be positive");
  if (!(photons > 0.0)) return InvalidArgumentError("simulate: photons must be positive");
  if (bounces < 3) return InvalidArgumentError("simulate: bounces must be at least 3");
  if (samples <= 0) return InvalidArgumentError("simulate: samples must be positive");
  if (!laser_origin.allFinite() || !sensor_origin.allFinite())
    return InvalidArgumentError("simulate: laser/sensor origin must be finite");
  if (max_subpaths < 1)
    return InvalidArgumentError(fmt::format("--max-subpaths {}: expected a positive count", max_subpaths));

  // In doubles: a non-confocal grid pair can hold more measurements than an int counts.
  const double sensor_points = static_cast<double>(grid.nx) * grid.ny;
  const double laser_points =
      laser_grid ? static_cast<double>(laser_grid->nx) * laser_grid->ny : sensor_points;
  const double measurements = laser_grid ? laser_points * sensor_points : sensor_points;
  const double values = measurements * time.bins;
  constexpr double kMaxValues = static_cast<double>(std::uint64_t{1} << 30);
  if (values > kMaxValues)
    return InvalidArgumentError(
        fmt::format("{:.3g} measurements x {} bins is {:.3g} histogram values, more than the limit of {:g} "
                    "(4 GiB); use a smaller --grid or fewer --bins",
                    measurements, time.bins, values, kMaxValues));
  if (bounces > 3) {
    const double subpaths = static_cast<double>(samples) * laser_points;
    if (subpaths > static_cast<double>(max_subpaths))
      return InvalidArgumentError(fmt::format(
          "--samples {} x {} laser points is {:.3g} subpaths, more than --max-subpaths {} (raise it for a "
          "long render)",
          samples, laser_points, subpaths, max_subpaths));
  }
  // The sensor model folds pile-up and afterpulses over one laser period, held in bins.
  if (sensor) {
    const double bin_width_ps = SecondsToPicoseconds(time.bin_width_s);
    const double period_bins = 1e12 / sensor->laser_repetition_rate_hz / bin_width_ps;
    constexpr double kMaxPeriodBins = 1 << 24;
    if (!(period_bins <= kMaxPeriodBins))
      return InvalidArgumentError(fmt::format(
          "{}: the laser period ({:.6g} Hz) spans {:.3g} bins of {} ps, more than the limit of {:g}; raise "
          "--bin-width-ps or the repetition rate",
          sensor_model_file.empty() ? "sensor model" : sensor_model_file, sensor->laser_repetition_rate_hz,
          period_bins, bin_width_ps, kMaxPeriodBins));
  }
  return Status::Ok();
}

namespace {

std::string SceneYaml(const SimulateOptions& o, const Mesh& mesh) {
  const SceneOptions& s = o.scene_options;
  std::ostringstream yaml;
  yaml << "scene: \"" << o.scene << "\"\n"
       << "depth_m: " << s.depth_m << "\nsize_m: " << s.size_m << "\ntilt_deg: " << s.tilt_deg
       << "\noffset_m: [" << s.offset.x() << ", " << s.offset.y() << ", " << s.offset.z() << "]\n"
       << "brdf: " << BrdfModelName(mesh.material.brdf) << "\ntriangles: " << mesh.num_faces() << "\n";
  return yaml.str();
}

}  // namespace

Result<Capture> SimulateCapture(const SimulateOptions& options, SimulateSummary* summary) {
  UMBRA_RETURN_IF_ERROR(options.Validate());
  const SensorModel sensor =
      options.sensor ? *options.sensor : (options.noiseless ? SensorModel::Ideal() : SensorModel{});
  const SceneOptions& scene_options = options.scene_options;
  UMBRA_ASSIGN_OR_RETURN(Mesh mesh, MakeScene(options.scene, scene_options));

  ScanGeometry geometry = options.laser_grid
                              ? ScanGeometry::LaserSensorGrids(*options.laser_grid, options.wall_size_m,
                                                               options.grid, options.wall_size_m)
                              : ScanGeometry::ConfocalGrid(options.grid, options.wall_size_m);
  geometry.laser_origin = options.laser_origin;
  geometry.sensor_origin = options.sensor_origin;
  Capture capture = Capture::Zeros(geometry, options.time);
  const std::string sensor_name =
      options.sensor_model_file.empty() ? "sensor model" : options.sensor_model_file;
  if (!sensor.gain.empty() && sensor.gain.size() != static_cast<size_t>(capture.num_measurements()))
    return InvalidArgumentError(fmt::format("{}: {} gains for {} measurements", sensor_name,
                                            sensor.gain.size(), capture.num_measurements()));

  // Render.
  nlohmann::json render_info;
  if (options.bounces == 3) {
    RenderOptions ro;
    ro.visibility = options.visibility;
    RenderSummary rs;
    UMBRA_RETURN_IF_ERROR(RenderTransients(mesh, ro, &capture, &rs));
    render_info = {{"renderer", "fast_three_bounce"},
                   {"seconds", rs.seconds},
                   {"elements", rs.elements},
                   {"visibility", options.visibility}};
  } else {
    PathTracerOptions po;
    po.max_bounces = options.bounces;
    po.samples_per_laser_point = options.samples;
    po.seed = options.seed;
    po.progress = options.progress;
    PathTracerSummary ps;
    UMBRA_RETURN_IF_ERROR(PathTraceTransients(mesh, po, &capture, &ps));
    render_info = {{"renderer", "path_tracer"},
                   {"seconds", ps.seconds},
                   {"bounces", options.bounces},
                   {"samples_per_laser_point", options.samples}};
  }
  // Scale to the requested photons per scan point (mean over the scan points).
  double total = 0.0;
  for (float v : capture.histograms) total += v;
  const double mean_per_point = total / capture.num_measurements();
  if (!(mean_per_point > 0.0))
    return InvalidArgumentError(
        fmt::format("scene '{}': no light reaches the sensor within the time axis "
                    "(check --depth, --bins, --bin-width-ps, --t-start-ps)",
                    options.scene));
  const double scale = options.photons / mean_per_point;
  for (float& v : capture.histograms) v = static_cast<float>(v * scale);

  SensorSimulationOptions so;
  so.seed = options.seed;
  so.poisson = !options.noiseless;
  SensorSimulationSummary ss;
  Status simulated = SimulateSensor(sensor, so, &capture, &ss);
  if (!simulated.ok())
    return options.sensor_model_file.empty() ? simulated : simulated.WithContext(options.sensor_model_file);

  capture.scene_info = SceneYaml(options, mesh);
  capture.provenance = {
      {"software", std::string("umbra ") + UmbraVersion()},
      {"command", "simulate"},
      {"scene", options.scene},
      {"scene_options",
       {{"depth_m", scene_options.depth_m},
        {"size_m", scene_options.size_m},
        {"tilt_deg", scene_options.tilt_deg},
        {"offset_m", {scene_options.offset.x(), scene_options.offset.y(), scene_options.offset.z()}},
        {"albedo", scene_options.albedo},
        {"brdf", BrdfModelName(mesh.material.brdf)},
        {"specular", mesh.material.specular}}},
      {"seed", options.seed},
      {"photons_per_point", options.photons},
      {"intensity_scale", scale},
      {"noiseless", options.noiseless},
      {"sensor_model_file", options.sensor_model_file},
      {"render", render_info},
  };
  if (summary) {
    summary->scene = std::move(mesh);
    summary->render = std::move(render_info);
    summary->intensity_scale = scale;
    summary->sensor = ss;
  }
  return capture;
}

}  // namespace umbra::sim
