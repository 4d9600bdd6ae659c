// `umbra reconstruct --method bp|fbp|lct|fk|phasor|synthesis --in C.h5 --out DIR [--volume ... --voxels N]`:
// runs one reconstruction method and writes the files of docs/contracts.md.
#include <fmt/format.h>

#include <chrono>
#include <map>
#include <sstream>

#include "core/capture_io.h"
#include "core/file_paths.h"
#include "recon/method.h"
#include "recon/outputs.h"
#include "recon/synthesis/synthesis_method.h"
#include "tools/command.h"
#include "tools/option_checks.h"
#include "tools/progress.h"
#include "tools/view_option.h"

namespace umbra::tools {
namespace {

Result<Bounds> ParseBounds(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      return InvalidArgumentError(fmt::format("--volume: '{}' is not a number", item));
    }
  }
  if (v.size() != 6)
    return InvalidArgumentError("--volume: expected xmin,xmax,ymin,ymax,zmin,zmax (6 numbers)");
  return Bounds{v[0], v[1], v[2], v[3], v[4], v[5]};
}

class ReconstructCommand : public Command {
 public:
  void Setup(CLI::App& sub) override {
    sub.description(
        "Reconstruct the hidden scene of a capture; writes volume.h5, surface.ply, depth.exr, depth.png, "
        "mip.png and report.json into --out.\n"
        "Which method for which capture:\n"
        "  confocal scan of a planar wall (laser = sensor point on a regular grid): lct (fast, the usual "
        "choice), fk (fast, robust on specular scenes), phasor (robust to noise), fbp/bp (light-cone "
        "backprojection)\n"
        "  non-confocal capture (separate laser and sensor points, e.g. a galvo scan): phasor, fbp or bp sum "
        "every (laser, sensor) pair exactly; lct and fk run on the midpoint approximation (fast, for a "
        "planar "
        "or nearly planar wall)\n"
        "  a wall that is not planar or not a regular grid: phasor, fbp or bp (the direct sum)\n"
        "  synthesis (any capture): fits a surface whose rendering matches the histograms; slow, the most "
        "accurate depths (docs/synthesis.md)\n"
        "Example: umbra reconstruct --method lct --in capture.h5 --out recon --downsample 4");
    sub.add_option("--method", method_, "bp | fbp | lct | fk | phasor | synthesis (see above)")
        ->required()
        ->check(CLI::IsMember(recon::MethodNames()));
    sub.add_option("--in", in_, "capture (native HDF5, tal, Zaragoza, LCT .mat, phasor .mat, galvo folder)")
        ->required();
    sub.add_option("--out", out_, "output folder")->required();
    sub.add_option("--volume", volume_,
                   "xmin,xmax,ymin,ymax,zmin,zmax in metres (default: the scanned wall "
                   "area and the depths the time axis reaches)")
        ->check(ParsedBy(ParseBounds, "XMIN,XMAX,YMIN,YMAX,ZMIN,ZMAX"));
    sub.add_option("--voxels", options_.voxels, "voxels per axis for bp/fbp, depth planes for phasor (64)")
        ->check(CLI::Range(1, recon::ReconOptions::kMaxVoxels));
    sub.add_option("--downsample", options_.downsample, "sum this many time bins first (1)");
    sub.add_option(
        "--gate", options_.gate_m,
        "zero bins with optical path below this, metres (default: the direct return found in the data)");
    sub.add_flag("--no-auto-gate", no_auto_gate_, "do not find and gate the direct return");
    snr_ =
        sub.add_option("--snr", options_.snr, "lct: Wiener signal-to-noise ratio (measured on the capture)");
    sub.add_flag("--retroreflective", options_.retroreflective,
                 "lct/fk: z^2 instead of the diffuse z^4 falloff");
    sub.add_option("--log-sigma", options_.log_sigma_voxels,
                   "fbp: Gaussian sigma of the LoG along z, voxels (1)");
    sub.add_option("--wavelength", options_.wavelength_m,
                   "phasor: virtual wavelength in metres (4x the wall spacing)")
        ->check(PositiveReal());
    sub.add_option("--cycles", options_.cycles, "phasor: cycles of the virtual pulse (4)");
    sub.add_option("--sigma0", synthesis_.sigma0_m,
                   "synthesis: upper bound of the blob size, metres (0: the wall spacing)");
    sub.add_option("--eta", synthesis_.eta,
                   "synthesis: weight of the area regulariser (< 0: from the noise)");
    sub.add_flag("--per-blob-albedo", synthesis_.per_blob_albedo,
                 "synthesis: fit an albedo per blob (surfaces whose parts differ in albedo)");
    sub.add_option("--loss", synthesis_.loss, "synthesis: poisson | l2")
        ->transform(CLI::CheckedTransformer(
            std::map<std::string, recon::synthesis::SynthesisLoss>{
                {"poisson", recon::synthesis::SynthesisLoss::kPoisson},
                {"l2", recon::synthesis::SynthesisLoss::kL2}},
            CLI::ignore_case));
    sub.add_option("--sensor-estimate", synthesis_.sensor_estimate,
                   "synthesis, for a capture that states no sensor model: none | background | full (full: "
                   "background, then the IRF tail fitted on the first level's surface)")
        ->transform(CLI::CheckedTransformer(
            std::map<std::string, recon::synthesis::SensorEstimateMode>{
                {"none", recon::synthesis::SensorEstimateMode::kNone},
                {"background", recon::synthesis::SensorEstimateMode::kBackground},
                {"full", recon::synthesis::SensorEstimateMode::kFull}},
            CLI::ignore_case));
    sub.add_option("--threshold", surface_.threshold, "depth map: fraction of the volume peak (0.25)");
    noise_sigmas_ = sub.add_option(
        "--noise-sigmas", surface_.noise_sigmas,
        "depth map: keep a column where its maximum exceeds its depth slice's median + this many "
        "robust sigmas (6; 0: off)");
    min_neighbours_ =
        sub.add_option("--min-neighbours", surface_.min_neighbours,
                       "depth map: of the 8 neighbours, how many need a surface within 2 cm (3; 0: off)");
    sub.add_option("--surface", surface_.mesh,
                   "surface.ply: depth (mesh of the depth map) | isosurface (marching cubes of the volume)")
        ->transform(CLI::CheckedTransformer(
            std::map<std::string, recon::SurfaceMesh>{{"depth", recon::SurfaceMesh::kDepth},
                                                      {"isosurface", recon::SurfaceMesh::kIsosurface}},
            CLI::ignore_case));
    sub.add_option("--iso-level", surface_.iso_level, "isosurface: fraction of the volume peak (0.5)");
    AddViewOption(sub, &previews_.view);
    sub.add_option("--threads", options_.threads, "threads (0: all)");
    sub.add_flag("--no-sensor-model", no_sensor_model_, "ignore the capture's sensor model");
    sub.add_option("--bin-width-ps", read_.bin_width_ps,
                   "bin width for files that do not store it (LCT .mat: 4)");
    sub.add_option("--length-unit", read_.length_unit, "phasor .mat positions: m or cm (detected)");
    AddForceFlag(sub, &force_);
  }

  Status Run(const CommonFlags& flags) override {
    const auto start = std::chrono::steady_clock::now();
    auto seconds = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    if (!volume_.empty()) {
      UMBRA_ASSIGN_OR_RETURN(Bounds b, ParseBounds(volume_));
      options_.volume = b;
    }
    options_.use_sensor_model = !no_sensor_model_;
    options_.auto_gate = !no_auto_gate_;
    options_.snr_from_capture = snr_->count() == 0;
    UMBRA_RETURN_IF_ERROR(options_.Validate());
    std::vector<NamedPath> inputs, outputs;
    for (const std::string& f : CaptureInputFiles(in_)) inputs.push_back({f, "--in"});
    for (const std::string& name : recon::ReconstructionFileNames())
      outputs.push_back({out_ + "/" + name, name + " in --out"});
    UMBRA_RETURN_IF_ERROR(CheckOutputPaths(inputs, outputs));
    UMBRA_RETURN_IF_ERROR(CheckNotOverwriting({{out_, "--out"}}, force_));
    UMBRA_RETURN_IF_ERROR(surface_.Validate());
    UMBRA_ASSIGN_OR_RETURN(auto method, recon::MakeMethod(method_));
    if (auto* synthesis = dynamic_cast<recon::synthesis::SynthesisMethod*>(method.get())) {
      UMBRA_RETURN_IF_ERROR(synthesis_.Validate());
      *synthesis->mutable_options() = synthesis_;
    }
    auto capture = ReadCapture(in_, read_);
    if (!capture.ok()) return capture.status();
    const double t_read = seconds();
    StageProgress progress("reconstruct " + method_, flags.progress_silenced());
    options_.progress = progress.Callback();
    recon::ReconSummary summary;
    auto volume = method->Reconstruct(*capture, options_, &summary);
    if (!volume.ok()) return volume.status().WithContext(fmt::format("{}: {}", in_, method_));
    const double t_recon = seconds() - t_read;

    nlohmann::json report = summary.ToJson();
    nlohmann::json params = options_.ToJson();
    params.update(summary.parameters);
    report["parameters"] = params;
    report["input"] = in_;
    report["timings_s"]["read"] = t_read;
    report["timings_s"]["reconstruct"] = t_recon;
    report["timings_s"]["total"] = seconds();  // reading and reconstruction; writing the files excluded
    nlohmann::json final_report = report;
    if (summary.noise_free_volume) {  // unless asked for, no noise statistics on a model's volume
      const recon::SurfaceOptions noise_free = recon::NoiseFreeSurfaceOptions(surface_);
      if (noise_sigmas_->count() == 0) surface_.noise_sigmas = noise_free.noise_sigmas;
      if (min_neighbours_->count() == 0) surface_.min_neighbours = noise_free.min_neighbours;
    }
    previews_.title = fmt::format("{}, {}", FileStem(in_), method_);
    UMBRA_RETURN_IF_ERROR(recon::WriteReconstruction(out_, *volume, surface_, &final_report, previews_));
    UMBRA_RETURN_IF_ERROR(method->WriteExtraOutputs(out_, previews_));

    nlohmann::json out = {{"method", method_},
                          {"out", out_},
                          {"volume", final_report["volume"]["shape"]},
                          {"surface_pixels", final_report["surface"]["surface_pixels"]},
                          {"threads", summary.threads},
                          {"reconstruct_s", t_recon},
                          {"total_s", seconds()}};
    PrintSummary(out, flags);
    return Status::Ok();
  }

 private:
  std::string method_, in_, out_, volume_;
  bool no_sensor_model_ = false, no_auto_gate_ = false, force_ = false;
  CLI::Option* snr_ = nullptr;
  CLI::Option* noise_sigmas_ = nullptr;
  CLI::Option* min_neighbours_ = nullptr;
  recon::ReconOptions options_;
  recon::SurfaceOptions surface_;
  recon::PreviewOptions previews_;
  recon::synthesis::SynthesisOptions synthesis_;
  CaptureReadOptions read_;
};

}  // namespace
std::unique_ptr<Command> MakeReconstructCommand() { return std::make_unique<ReconstructCommand>(); }
}  // namespace umbra::tools
