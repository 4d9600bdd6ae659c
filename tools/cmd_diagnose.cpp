// `umbra diagnose --in C.h5 (--scene MESH.ply | --recon DIR) --out DIR`: fit the three-bounce forward model
// with the capture's sensor model to the recording, locate where they differ, try the sensor-side effects
// (recon/diagnose/effect.h), keep the significant ones by BIC, refit them together and write report.json,
// report.md, residual PNGs and the predicted histograms before and after.
#include <fmt/format.h>

#include <filesystem>

#include "core/capture_io.h"
#include "core/mesh_io.h"
#include "recon/diagnose/diagnose.h"
#include "recon/diagnose/reduce_capture.h"
#include "recon/diagnose/report_files.h"
#include "tools/command.h"
#include "tools/progress.h"
#include "tools/view_option.h"

namespace umbra::tools {
namespace {

class DiagnoseCommand : public Command {
 public:
  void Setup(CLI::App& sub) override {
    sub.description(
        "Locate where a recording and the simulation of its scene differ, name the missing physics, model it "
        "and show the fit improve");
    sub.add_option("--in", in_, "capture (any format Umbra reads)")->required();
    CLI::Option_group* scene = sub.add_option_group("scene", "the hidden scene: exactly one of");
    scene->add_option("--scene", scene_, "mesh of the hidden scene (PLY/OBJ, wall coordinates)");
    scene->add_option("--recon", recon_, "reconstruction folder: its surface.ply is the scene");
    scene->require_option(1);
    sub.add_option("--out", out_, "output folder")->required();
    sub.add_option("--bic-threshold", options_.bic_threshold,
                   "accept an effect when it lowers BIC by more than this (10)");
    sub.add_option("--min-deviance-share", options_.min_deviance_share,
                   "... and removes at least this share of the deviance (0.005)");
    sub.add_option("--max-effects", options_.max_effects, "at most this many accepted effects (3)");
    sub.add_option("--albedo-degree", options_.albedo_degree,
                   "degree of the albedo polynomial over the wall, fitted with every model (2; 0: none)");
    sub.add_option("--effects", options_.effects,
                   "the effects tried, name or name/variant, comma-separated (all but "
                   "time_offset/per_point and geometry_error/similarity, tried only when named)")
        ->delimiter(',');
    sub.add_option("--point-step", reduce_.point_step, "diagnose every k-th point of a confocal grid (1)");
    sub.add_option("--downsample", reduce_.time_downsample, "sum this many time bins first (1)");
    sub.add_option("--first-bin", reduce_.first_bin,
                   "drop the bins before this one (input bins), e.g. the direct wall return (0)");
    sub.add_flag("--visibility", options_.accuracy.visibility, "render with self-occlusion (Embree)");
    AddViewOption(sub, &view_);
    AddForceFlag(sub, &force_);
  }

  Status Run(const CommonFlags& flags) override {
    UMBRA_RETURN_IF_ERROR(CheckNotOverwriting({{out_, "--out"}}, force_));
    const std::string mesh_path = scene_.empty() ? recon_ + "/surface.ply" : scene_;
    if (!recon_.empty() && !std::filesystem::exists(mesh_path))
      return NotFoundError(fmt::format("{}: no surface.ply in the reconstruction folder", recon_));
    UMBRA_ASSIGN_OR_RETURN(const Capture recorded, ReadCapture(in_));
    auto reduced = recon::diagnose::ReduceCapture(recorded, reduce_);
    if (!reduced.ok()) return reduced.status().WithContext(in_);
    const Capture& capture = *reduced;
    UMBRA_ASSIGN_OR_RETURN(const Mesh mesh, ReadMesh(mesh_path));
    if (mesh.num_faces() == 0) return FormatError(fmt::format("{}: the mesh has no faces", mesh_path));
    StageProgress progress("diagnose", flags.progress_silenced());
    options_.progress = progress.Callback();
    auto summary = recon::diagnose::Diagnose(capture, mesh, options_);
    if (!summary.ok()) return summary.status().WithContext(in_);
    const nlohmann::json inputs = {{"capture", in_},
                                   {"scene", mesh_path},
                                   {"point_step", reduce_.point_step},
                                   {"downsample", reduce_.time_downsample},
                                   {"first_bin", reduce_.first_bin},
                                   {"albedo_degree", options_.albedo_degree},
                                   {"effects", options_.effects},
                                   {"view", PictureViewName(view_)}};
    UMBRA_RETURN_IF_ERROR(recon::diagnose::WriteDiagnosis(out_, capture, *summary, inputs, view_));
    nlohmann::json brief = {{"out", out_},
                            {"verdict", summary->verdict},
                            {"base_deviance", summary->base_deviance},
                            {"final_deviance", summary->final_deviance},
                            {"seconds", summary->seconds}};
    PrintSummary(brief, flags);
    return Status::Ok();
  }

 private:
  std::string in_, scene_, recon_, out_;
  bool force_ = false;
  PictureView view_ = PictureView::kWall;
  recon::diagnose::DiagnoseOptions options_;
  recon::diagnose::ReduceOptions reduce_;
};

}  // namespace
std::unique_ptr<Command> MakeDiagnoseCommand() { return std::make_unique<DiagnoseCommand>(); }
}  // namespace umbra::tools
