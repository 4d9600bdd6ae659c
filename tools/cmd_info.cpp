// `umbra info FILE...`: what a capture, PTU, mesh, volume or EXR image holds (docs/contracts.md).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "acquisition/ptu_file.h"
#include "acquisition/ptu_stats.h"
#include "core/capture_io.h"
#include "core/capture_summary.h"
#include "core/exr_io.h"
#include "core/file_head.h"
#include "core/file_paths.h"
#include "core/json_io.h"
#include "core/mesh_io.h"
#include "core/volume_io.h"
#include "recon/outputs.h"
#include "recon/preprocess.h"
#include "tools/command.h"

namespace umbra::tools {
namespace {

namespace fs = std::filesystem;

std::string Extension(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

Result<nlohmann::json> DescribeMesh(const std::string& path) {
  UMBRA_ASSIGN_OR_RETURN(Mesh mesh, ReadMesh(path));
  Eigen::Vector3d lo, hi;
  mesh.bounding_box(&lo, &hi);
  return nlohmann::json{
      {"format", ReadFileHead(path, 3) == "ply" ? "ply" : "obj"},
      {"vertices", mesh.num_vertices()},
      {"faces", mesh.num_faces()},
      {"area_m2", mesh.total_area()},
      {"bounds_m", {{"x", {lo.x(), hi.x()}}, {"y", {lo.y(), hi.y()}}, {"z", {lo.z(), hi.z()}}}},
      {"albedo", !mesh.vertex_albedo.empty() ? "per vertex"
                 : !mesh.face_albedo.empty() ? "per face"
                                             : "uniform"}};
}

Result<nlohmann::json> DescribeVolume(const std::string& path) {
  UMBRA_ASSIGN_OR_RETURN(Volume v, ReadVolume(path));
  auto range = [](const std::vector<double>& a) { return nlohmann::json{a.front(), a.back()}; };
  return nlohmann::json{{"format", "volume_h5"}, {"voxels", {v.nx, v.ny, v.nz}},
                        {"x_m", range(v.x)},     {"y_m", range(v.y)},
                        {"z_m", range(v.z)},     {"max_value", v.max_value()}};
}

Result<nlohmann::json> DescribeExr(const std::string& path) {
  UMBRA_ASSIGN_OR_RETURN(Image image, ReadExr(path));
  size_t nan = 0;
  float lo = INFINITY, hi = -INFINITY;
  for (float p : image.pixels) {
    if (std::isnan(p)) {
      ++nan;
      continue;
    }
    lo = std::min(lo, p);
    hi = std::max(hi, p);
  }
  nlohmann::json j = {
      {"format", "exr"}, {"width", image.width}, {"height", image.height}, {"nan_pixels", nan}};
  if (nan < image.pixels.size()) j["range"] = {lo, hi};
  return j;
}

// A folder of `umbra reconstruct` (report.json beside volume.h5): the method, the volume's shape and extent,
// the surface found and the keys report.json holds.
Result<nlohmann::json> DescribeReconstruction(const std::string& dir) {
  UMBRA_ASSIGN_OR_RETURN(const nlohmann::json report, ReadJsonFile(dir + "/report.json"));
  UMBRA_ASSIGN_OR_RETURN(nlohmann::json volume, DescribeVolume(dir + "/volume.h5"));
  volume.erase("format");
  nlohmann::json keys = nlohmann::json::array();
  for (const auto& [key, value] : report.items()) keys.push_back(key);
  nlohmann::json files = nlohmann::json::array();
  for (const std::string& name : recon::ReconstructionFileNames())
    if (fs::exists(dir + "/" + name)) files.push_back(name);
  nlohmann::json j = {{"format", "reconstruction"},
                      {"method", report.value("method", "")},
                      {"input", report.value("input", "")},
                      {"volume", volume},
                      {"depth_range_m", volume["z_m"]},
                      {"files", files},
                      {"report_keys", keys}};
  if (report.contains("surface") && report["surface"].contains("surface_pixels"))
    j["surface_pixels"] = report["surface"]["surface_pixels"];
  if (report.contains("timings_s") && report["timings_s"].contains("total"))
    j["reconstruct_s"] = report["timings_s"]["total"];
  return j;
}

Result<nlohmann::json> Describe(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return NotFoundError(path + ": file not found");
  if (fs::is_directory(path, ec) && fs::exists(path + "/report.json", ec) &&
      fs::exists(path + "/volume.h5", ec))
    return DescribeReconstruction(path);
  if (!fs::is_directory(path, ec)) {
    UMBRA_RETURN_IF_ERROR(CheckRegularFile(path));
    if (fs::file_size(path, ec) == 0) return FormatError(path + ": file is empty");
    if (acquisition::IsPtuFile(path)) {
      UMBRA_ASSIGN_OR_RETURN(nlohmann::json j, acquisition::DescribePtu(path));
      j["format"] = "ptu";
      return j;
    }
    const std::string ext = Extension(path);
    if (ReadFileHead(path, 3) == "ply" || ext == ".ply" || ext == ".obj") return DescribeMesh(path);
    if (ReadFileHead(path, 4) == "\x76\x2f\x31\x01" || ext == ".exr") return DescribeExr(path);
    if (IsVolumeFile(path)) return DescribeVolume(path);
  }
  UMBRA_ASSIGN_OR_RETURN(std::string format, DetectCaptureFormat(path));
  UMBRA_ASSIGN_OR_RETURN(Capture capture, ReadCapture(path));
  nlohmann::json j = {{"format", format}};
  j.update(SummarizeCapture(capture));
  // What the reconstruction defaults will do: where the direct return and the signal are.
  UMBRA_ASSIGN_OR_RETURN(recon::PreparedCapture prep, recon::Prepare(capture, recon::ReconOptions{}));
  j["time_profile"] = prep.used["time_profile"];
  const Bounds b = recon::DefaultBounds(prep);
  j["default_depth_window_m"] = {b.zmin, b.zmax};
  return j;
}

class InfoCommand : public Command {
 public:
  void Setup(CLI::App& sub) override {
    sub.add_option("files", files_,
                   "captures (.h5, .mat, galvo folder), PTU, meshes (.ply, .obj), volume.h5, .exr, a "
                   "reconstruction folder (umbra reconstruct --out)")
        ->required();
  }
  Status Run(const CommonFlags& flags) override {
    nlohmann::json all = nlohmann::json::array();
    for (const std::string& path : files_) {
      UMBRA_ASSIGN_OR_RETURN(nlohmann::json summary, Describe(path));
      nlohmann::json entry = {{"file", path}};
      entry.update(summary);
      all.push_back(entry);
    }
    // One JSON object per line and file (JSON Lines); as text, a blank line between files.
    for (size_t i = 0; i < all.size(); ++i) {
      if (i > 0 && !flags.json && !flags.quiet) std::printf("\n");
      PrintSummary(all[i], flags);
    }
    return Status::Ok();
  }

 private:
  std::vector<std::string> files_;
};

}  // namespace
std::unique_ptr<Command> MakeInfoCommand() { return std::make_unique<InfoCommand>(); }
}  // namespace umbra::tools
