// `umbra evaluate --recon DIR --truth MESH.ply [--out m.json]`: coverage of the true silhouette, depth error
// and excess area of a reconstruction against a ground-truth mesh, with a PNG error map.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "core/file_paths.h"
#include "core/json_io.h"
#include "core/mesh_io.h"
#include "recon/evaluate.h"
#include "recon/outputs.h"
#include "recon/surface.h"
#include "tools/command.h"
#include "tools/option_checks.h"
#include "tools/view_option.h"

namespace umbra::tools {
namespace {

class EvaluateCommand : public Command {
 public:
  void Setup(CLI::App& sub) override {
    sub.description("Compare a reconstruction folder with a ground-truth mesh (wall coordinates, metres)");
    sub.add_option("--recon", recon_, "folder written by `umbra reconstruct`")->required();
    sub.add_option("--truth", truth_, "ground-truth mesh (PLY or OBJ)")->required();
    sub.add_option("--out", out_, "metrics JSON file");
    sub.add_option("--error-map", error_map_,
                   "error map PNG (default: beside --out, else RECON/error_map.png)");
    sub.add_option("--max-error", max_error_m_, "top of the map's depth error scale, metres (0.05)")
        ->check(PositiveReal());
    AddViewOption(sub, &view_);
    AddForceFlag(sub, &force_);
  }

  Status Run(const CommonFlags& flags) override {
    std::string map_path = error_map_;
    if (map_path.empty())
      map_path = out_.empty() ? recon_ + "/error_map.png"
                              : std::filesystem::path(out_).replace_extension(".png").string();
    std::vector<NamedPath> inputs = {{truth_, "--truth"}};
    for (const std::string& name : recon::ReconstructionFileNames())
      inputs.push_back({recon_ + "/" + name, name + " of --recon"});
    UMBRA_RETURN_IF_ERROR(CheckOutputPaths(inputs, {{out_, "--out"}, {map_path, "--error-map"}}));
    UMBRA_RETURN_IF_ERROR(CheckNotOverwriting({{out_, "--out"}, {map_path, "--error-map"}}, force_));
    UMBRA_ASSIGN_OR_RETURN(recon::ReconstructionFiles files, recon::ReadReconstruction(recon_));
    UMBRA_ASSIGN_OR_RETURN(Mesh mesh, ReadMesh(truth_));
    if (mesh.num_faces() == 0) return FormatError(fmt::format("{}: the mesh has no faces", truth_));
    const Volume& v = files.volume;
    const Image truth = recon::TruthDepthMap(mesh, v.x, v.y);
    const double area = std::abs(v.voxel_size_x() * v.voxel_size_y());
    const recon::Evaluation e = recon::EvaluateDepth(files.depth, truth, area);
    nlohmann::json j = e.ToJson();
    j["recon"] = recon_;
    j["truth"] = truth_;
    j["error_map"] = map_path;
    // The map and the metrics appear together or not at all.
    UMBRA_RETURN_IF_ERROR(recon::WriteErrorMap(
        map_path, recon::MakeErrorMaps(files.depth, truth), v.x, v.y, max_error_m_,
        fmt::format("{} against {}: error map", FileStem(recon_), FileStem(truth_)), view_));
    if (!out_.empty()) {
      if (Status s = WriteJsonFile(out_, j); !s.ok()) {
        std::error_code ec;
        std::filesystem::remove(map_path, ec);
        return s;
      }
    }
    PrintSummary(j, flags);
    return Status::Ok();
  }

 private:
  std::string recon_, truth_, out_, error_map_;
  double max_error_m_ = 0.05;
  PictureView view_ = PictureView::kWall;
  bool force_ = false;
};

}  // namespace
std::unique_ptr<Command> MakeEvaluateCommand() { return std::make_unique<EvaluateCommand>(); }
}  // namespace umbra::tools
