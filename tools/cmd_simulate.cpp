// `umbra simulate`: render a capture of a hidden scene (docs/contracts.md) with the fast
// three-bounce renderer (or the path tracer for --bounces > 3), scale it to --photons expected detected
// photons per scan point, apply the sensor model and Poisson noise (unless --noiseless), and write the
// native HDF5 plus a PNG streak image of one row. The pipeline is sim::SimulateCapture (shared with the
// Python module); this file parses the options and writes the outputs.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <fmt/format.h>

#include "core/capture_io.h"
#include "core/file_paths.h"
#include "core/image.h"
#include "core/mesh_io.h"
#include "core/units.h"
#include "core/wall_pictures.h"
#include "sim/scenes.h"
#include "sim/simulate_capture.h"
#include "tools/command.h"
#include "tools/option_checks.h"
#include "tools/progress.h"
#include "tools/view_option.h"

namespace umbra::tools {
namespace {

Result<GridSize> ParseGrid(const std::string& text, const char* flag) {
  int nx = 0, ny = 0;
  char x = 0, extra = 0;
  std::istringstream in(text);
  constexpr int kMaxSide = 1024;
  if (!(in >> nx >> x >> ny) || (x != 'x' && x != 'X') || (in >> extra) || nx <= 0 || ny <= 0 ||
      nx > kMaxSide || ny > kMaxSide)
    return InvalidArgumentError(
        fmt::format("{} '{}': expected NxM with N and M in 1..{} (e.g. 32x32)", flag, text, kMaxSide));
  return GridSize{nx, ny};
}

Result<Eigen::Vector3d> ParseVector(const std::string& text, const char* flag) {
  Eigen::Vector3d v;
  char c1 = 0, c2 = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> v.x() >> c1 >> v.y() >> c2 >> v.z()) || c1 != ',' || c2 != ',' || (in >> extra) ||
      !v.allFinite())
    return InvalidArgumentError(fmt::format("{} '{}': expected x,y,z in metres", flag, text));
  return v;
}

Result<BrdfModel> ParseBrdf(const std::string& name) {
  if (name == "lambertian") return BrdfModel::kLambertian;
  if (name == "blinn_phong" || name == "blinn-phong") return BrdfModel::kBlinnPhong;
  if (name == "ggx") return BrdfModel::kGgx;
  return InvalidArgumentError("--brdf '" + name + "': expected lambertian, blinn_phong or ggx");
}

// One row of the wall grid (sensor y index `row`; the first laser for laser x sensor grids) as a streak
// figure: x on the wall across (in `view`), time down, counts in colour.
Status WriteStreakFigure(const std::string& path, const Capture& c, int row, const std::string& title,
                         PictureView view) {
  const GridSize g = c.geometry.sensor_grid;
  Image img = Image::Zeros(g.nx, c.time.bins);
  std::vector<double> x;
  for (int ix = 0; ix < g.nx; ++ix) {
    const auto h = c.histogram(ix * g.ny + row);  // first laser: measurement index == sensor index
    x.push_back(c.geometry.sensor_points[ix * g.ny + row].x());
    for (int b = 0; b < c.time.bins; ++b) img.at(ix, b) = h[b];
  }
  float vmax = 0.0f;
  for (float v : img.pixels) vmax = std::max(vmax, v);
  const ColourScale counts{Colormap::kInferno, 0.0, vmax > 0 ? vmax : 1.0, "counts per bin"};
  return WriteImageFigure(path, {title, {StreakPanel(img, x, c.time, 0, view, counts)}});
}

CLI::Validator XyzOption(const char* flag) {
  return ParsedBy([flag](const std::string& t) { return ParseVector(t, flag); }, "X,Y,Z");
}

class SimulateCommand : public Command {
 public:
  void Setup(CLI::App& sub) override {
    sub.add_option("--scene", options_.scene,
                   "MESH.ply|MESH.obj|builtin:NAME (T, S, L, plate, sphere, bowl, mannequin)")
        ->required();
    sub.add_flag("--confocal", confocal_,
                 "confocal scan: laser and sensor at the same wall points (default)");
    sub.add_option("--laser-grid", laser_grid_,
                   "non-confocal: every laser point of this NxM grid (over the same "
                   "wall size) with every sensor point")
        ->check(ParsedBy([](const std::string& t) { return ParseGrid(t, "--laser-grid"); }, "NxM"));
    sub.add_option("--grid", grid_, "sensor (and confocal) grid NxM; cell centres -S/2 + (i + 0.5) S/N")
        ->default_val("32x32")
        ->check(ParsedBy([](const std::string& t) { return ParseGrid(t, "--grid"); }, "NxM"));
    sub.add_option("--wall-size", options_.wall_size_m, "side of the scanned wall square in metres")
        ->default_val(1.0);
    sub.add_option("--bins", bins_, "time bins per histogram")->default_val(512);
    sub.add_option("--bin-width-ps", bin_width_ps_, "bin width in picoseconds")->default_val(16.0);
    sub.add_option("--t-start-ps", t_start_ps_, "time of the left edge of bin 0 in picoseconds")
        ->default_val(0.0);
    sub.add_flag(
        "--include-wall-legs", wall_legs_,
        "the time axis includes the laser->wall and wall->sensor legs (from --laser-origin/--sensor-origin)");
    sub.add_option("--laser-origin", laser_origin_, "laser position x,y,z in metres")
        ->default_val("0,0,-1")
        ->check(XyzOption("--laser-origin"));
    sub.add_option("--sensor-origin", sensor_origin_, "SPAD position x,y,z in metres")
        ->default_val("0,0,-1")
        ->check(XyzOption("--sensor-origin"));
    sub.add_option("--sensor", sensor_path_,
                   "sensor model JSON (docs/contracts.md); default: the standard model");
    sub.add_option(
           "--photons", options_.photons,
           "expected detected signal photons per scan point, averaged over the scan points (scales the "
           "rendered intensity before the sensor model)")
        ->default_val(1e5);
    sub.add_option("--seed", options_.seed, "random seed (sensor noise, path tracer)")
        ->default_val(0)
        ->check(NonNegativeReal());
    sub.add_flag(
        "--noiseless", options_.noiseless,
        "write the expected histograms (float) instead of sampled counts; without --sensor a perfect "
        "detector");
    sub.add_option("--out", out_, "output capture (native HDF5)")->required();
    sub.add_option("--depth", options_.scene_options.depth_m,
                   "distance of the scene centre from the wall (m)")
        ->default_val(0.5);
    sub.add_option("--scene-size", options_.scene_options.size_m, "extent of a built-in scene (m)")
        ->default_val(0.5);
    sub.add_option("--tilt", options_.scene_options.tilt_deg, "rotation about the vertical axis (degrees)")
        ->default_val(0.0);
    sub.add_option("--offset", offset_, "translation x,y,z of the scene (m)")
        ->default_val("0,0,0")
        ->check(XyzOption("--offset"));
    sub.add_option("--albedo", albedo_, "albedo (built-ins; files too when given)");
    sub.add_option("--brdf", brdf_, "lambertian | blinn_phong | ggx")
        ->default_val("lambertian")
        ->check(ParsedBy(ParseBrdf, "BRDF"));
    sub.add_option("--specular", options_.scene_options.material.specular, "weight of the glossy lobe")
        ->default_val(0.0);
    sub.add_option("--shininess", options_.scene_options.material.shininess, "Blinn-Phong exponent")
        ->default_val(50.0);
    sub.add_option("--roughness", options_.scene_options.material.roughness, "GGX roughness alpha")
        ->default_val(0.3);
    sub.add_flag("--visibility", options_.visibility, "self-occlusion in the fast renderer (Embree)");
    sub.add_option("--bounces", options_.bounces,
                   "3: fast three-bounce renderer; more: path tracer with interreflections")
        ->default_val(3);
    sub.add_option("--samples", options_.samples, "path tracer: subpaths per laser point")
        ->default_val(1 << 20);
    sub.add_option("--max-subpaths", options_.max_subpaths,
                   "path tracer: refuse renders of more subpaths in all (samples x laser points); raise it "
                   "for a long render")
        ->default_val(options_.max_subpaths);
    sub.add_option("--streak-png", streak_png_, "PNG of one grid row over time (default: OUT_streak.png)");
    AddViewOption(sub, &view_);
    sub.add_option("--streak-row", streak_row_,
                   "grid row (y index) of the streak image (default: the middle)");
    sub.add_option("--scene-out", scene_out_,
                   "also write the placed scene mesh (wall coordinates) as PLY: the ground truth for `umbra "
                   "evaluate`");
    AddForceFlag(sub, &force_);
  }

  Status Run(const CommonFlags& flags) override {
    // Parse and check everything before any work.
    UMBRA_ASSIGN_OR_RETURN(const GridSize grid, ParseGrid(grid_, "--grid"));
    UMBRA_ASSIGN_OR_RETURN(options_.scene_options.offset, ParseVector(offset_, "--offset"));
    UMBRA_ASSIGN_OR_RETURN(const Eigen::Vector3d laser_origin, ParseVector(laser_origin_, "--laser-origin"));
    UMBRA_ASSIGN_OR_RETURN(const Eigen::Vector3d sensor_origin,
                           ParseVector(sensor_origin_, "--sensor-origin"));
    UMBRA_ASSIGN_OR_RETURN(options_.scene_options.material.brdf, ParseBrdf(brdf_));
    if (albedo_) {
      options_.scene_options.albedo = *albedo_;
      options_.scene_options.override_file_albedo = true;
    }
    if (confocal_ && !laser_grid_.empty())
      return InvalidArgumentError("--confocal and --laser-grid exclude each other");
    UMBRA_RETURN_IF_ERROR(CheckRanges());
    const int row = streak_row_ ? *streak_row_ : grid.ny / 2;
    if (row < 0 || row >= grid.ny)
      return InvalidArgumentError(fmt::format("--streak-row {}: the grid has rows 0..{}", row, grid.ny - 1));
    const std::string png =
        !streak_png_.empty() ? streak_png_
                             : (std::filesystem::path(out_).replace_extension("").string() + "_streak.png");
    UMBRA_RETURN_IF_ERROR(
        CheckOutputPaths({{options_.scene.rfind("builtin:", 0) == 0 ? "" : options_.scene, "--scene"},
                          {sensor_path_, "--sensor"}},
                         {{out_, "--out"}, {png, "--streak-png"}, {scene_out_, "--scene-out"}}));
    UMBRA_RETURN_IF_ERROR(
        CheckNotOverwriting({{out_, "--out"}, {png, "--streak-png"}, {scene_out_, "--scene-out"}}, force_));
    sim::SimulateOptions options = options_;  // what the flags bound directly, then the parsed rest
    options.grid = grid;
    if (!laser_grid_.empty()) {
      UMBRA_ASSIGN_OR_RETURN(options.laser_grid, ParseGrid(laser_grid_, "--laser-grid"));
    }
    options.time =
        TimeAxis{bins_, PicosecondsToSeconds(bin_width_ps_), PicosecondsToSeconds(t_start_ps_), wall_legs_};
    options.laser_origin = laser_origin;
    options.sensor_origin = sensor_origin;
    options.sensor_model_file = sensor_path_;
    if (!sensor_path_.empty()) {
      UMBRA_ASSIGN_OR_RETURN(options.sensor, ReadSensorModelFile(sensor_path_));
    }
    UMBRA_RETURN_IF_ERROR(options.Validate());
    StageProgress progress("simulate", flags.progress_silenced());
    options.progress = progress.Callback();
    sim::SimulateSummary summary;
    UMBRA_ASSIGN_OR_RETURN(const Capture capture, sim::SimulateCapture(options, &summary));
    const Mesh& mesh = summary.scene;
    const sim::SensorSimulationSummary& ss = summary.sensor;
    const nlohmann::json& render_info = summary.render;

    // Outputs: the PNG first, then the capture; nothing is left behind on failure.
    UMBRA_RETURN_IF_ERROR(
        WriteStreakFigure(png, capture, row,
                          fmt::format("{}: streak of grid row {} (y = {:.3f} m)", FileStem(out_), row,
                                      capture.geometry.sensor_points[row].y()),
                          view_));
    Status written = scene_out_.empty() ? Status::Ok() : WritePly(mesh, scene_out_);
    if (written.ok()) written = WriteCapture(capture, out_);
    if (!written.ok()) {
      std::error_code ec;
      std::filesystem::remove(png, ec);
      if (!scene_out_.empty()) std::filesystem::remove(scene_out_, ec);
      return written;
    }
    PrintSummary({{"out", out_},
                  {"streak_png", png},
                  {"scene_out", scene_out_},
                  {"measurements", capture.num_measurements()},
                  {"bins", bins_},
                  {"triangles", mesh.num_faces()},
                  {"render_seconds", render_info["seconds"]},
                  {"expected_signal_counts", ss.expected_signal_counts},
                  {"expected_background_counts", ss.expected_background_counts},
                  {"total_counts", ss.total_counts},
                  {"noiseless", options.noiseless},
                  {"seed", options.seed}},
                 flags);
    return Status::Ok();
  }

 private:
  // Every number in range where it enters: finite, and within limits that keep the work bounded.
  Status CheckRanges() const {
    auto in = [](double v, double lo, double hi, const char* flag, const char* unit) -> Status {
      if (!(v >= lo && v <= hi))
        return InvalidArgumentError(fmt::format("{} {:.6g}: expected {:g}..{:g}{}", flag, v, lo, hi, unit));
      return Status::Ok();
    };
    auto positive = [](double v, double hi, const char* flag, const char* unit) -> Status {
      if (!(v > 0 && v <= hi))
        return InvalidArgumentError(
            fmt::format("{} {:.6g}: expected a positive value up to {:g}{}", flag, v, hi, unit));
      return Status::Ok();
    };
    UMBRA_RETURN_IF_ERROR(positive(options_.wall_size_m, 1000, "--wall-size", " m"));
    if (bins_ <= 0 || bins_ > TimeAxis::kMaxBins)
      return InvalidArgumentError(fmt::format("--bins {}: expected 1..{}", bins_, TimeAxis::kMaxBins));
    UMBRA_RETURN_IF_ERROR(
        positive(bin_width_ps_, SecondsToPicoseconds(TimeAxis::kMaxBinWidthS), "--bin-width-ps", " ps"));
    const double max_time_ps = SecondsToPicoseconds(TimeAxis::kMaxTimeS);
    UMBRA_RETURN_IF_ERROR(in(t_start_ps_, -max_time_ps, max_time_ps, "--t-start-ps", " ps"));
    if (!(bins_ * bin_width_ps_ <= max_time_ps))
      return InvalidArgumentError(
          fmt::format("--bins x --bin-width-ps spans {:.6g} ps, more than the limit of {:g} ps",
                      bins_ * bin_width_ps_, max_time_ps));
    UMBRA_RETURN_IF_ERROR(positive(options_.photons, 1e12, "--photons", " photons per point"));
    UMBRA_RETURN_IF_ERROR(positive(options_.scene_options.depth_m, 1000, "--depth", " m"));
    UMBRA_RETURN_IF_ERROR(positive(options_.scene_options.size_m, 1000, "--scene-size", " m"));
    UMBRA_RETURN_IF_ERROR(in(options_.scene_options.tilt_deg, -360, 360, "--tilt", " degrees"));
    if (albedo_) UMBRA_RETURN_IF_ERROR(in(*albedo_, 0, 1, "--albedo", ""));
    UMBRA_RETURN_IF_ERROR(in(options_.scene_options.material.specular, 0, 1, "--specular", ""));
    UMBRA_RETURN_IF_ERROR(in(options_.scene_options.material.shininess, 0, 1e6, "--shininess", ""));
    UMBRA_RETURN_IF_ERROR(
        positive(options_.scene_options.material.roughness, 1, "--roughness", " (GGX alpha)"));
    if (options_.bounces < 3 || options_.bounces > 64)
      return InvalidArgumentError(fmt::format("--bounces {}: expected 3..64", options_.bounces));
    if (options_.samples < 1)
      return InvalidArgumentError(fmt::format("--samples {}: expected a positive count", options_.samples));
    return Status::Ok();
  }

  // The pipeline's options the flags set as they are; the rest are parsed into it in Run.
  sim::SimulateOptions options_;
  std::string grid_, laser_grid_, offset_, laser_origin_, sensor_origin_, sensor_path_, out_, brdf_,
      streak_png_, scene_out_;
  bool confocal_ = false, wall_legs_ = false, force_ = false;
  double bin_width_ps_ = 16.0, t_start_ps_ = 0.0;
  int bins_ = 512;
  std::optional<double> albedo_;
  std::optional<int> streak_row_;
  PictureView view_ = PictureView::kWall;
};

}  // namespace
std::unique_ptr<Command> MakeSimulateCommand() { return std::make_unique<SimulateCommand>(); }
}  // namespace umbra::tools
