#include "core/capture_io.h"
#include "core/file_head.h"
#include "core/file_paths.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "core/atomic_file.h"
#include "core/internal/capture_readers.h"
#include "core/internal/hdf5_file.h"
#include "core/internal/umbra_metadata.h"
#include "core/mat_file.h"

namespace umbra {

namespace internal {

void SetCountsOrHistograms(Capture& c, const std::vector<double>& values) {
  const bool integral = std::all_of(values.begin(), values.end(), [](double v) {
    return v >= 0 && v <= std::numeric_limits<std::uint32_t>::max() && v == std::floor(v);
  });
  c.histograms.assign(values.begin(), values.end());
  c.raw_counts.clear();
  if (integral) c.raw_counts.assign(values.begin(), values.end());
}

}  // namespace internal

Status CaptureReadOptions::Validate() const {
  if (!(bin_width_ps >= 0) || !std::isfinite(bin_width_ps))
    return InvalidArgumentError(
        fmt::format("bin width must be positive (or 0 for the default), got {} ps", bin_width_ps));
  if (!length_unit.empty() && length_unit != "m" && length_unit != "cm")
    return InvalidArgumentError(fmt::format("length unit must be 'm' or 'cm', got '{}'", length_unit));
  return Status::Ok();
}

namespace {

namespace fs = std::filesystem;

bool IsGalvoFolder(const fs::path& folder) {
  std::error_code ec;
  return fs::exists(folder / "data_tuan.mat", ec) && fs::exists(folder / "laserpoints.mat", ec) &&
         fs::exists(folder / "detectpoints.mat", ec);
}

Result<std::string> DetectMatFormat(const std::string& path) {
  UMBRA_ASSIGN_OR_RETURN(std::vector<std::string> names, ListMatVariables(path));
  auto has = [&](const char* n) { return std::find(names.begin(), names.end(), n) != names.end(); };
  if (has("rect_data")) return std::string("lct_mat");
  if (has("dataset")) return std::string("phasor_mat");
  const fs::path parent = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
  if (has("counts") && IsGalvoFolder(parent)) return std::string("galvo_nonconfocal");
  return FormatError(path +
                     ": .mat file is not a known capture (no 'rect_data' (LCT), 'dataset' (phasor field) "
                     "or 'counts' with laserpoints.mat/detectpoints.mat beside it)");
}

}  // namespace

Result<std::string> DetectCaptureFormat(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return NotFoundError(path + ": file not found");
  if (fs::is_directory(path, ec)) {
    if (IsGalvoFolder(path)) return std::string("galvo_nonconfocal");
    return FormatError(path +
                       ": folder is not a known capture (expected data_tuan.mat, laserpoints.mat and "
                       "detectpoints.mat of the galvo non-confocal capture)");
  }
  UMBRA_RETURN_IF_ERROR(CheckRegularFile(path));
  if (fs::file_size(path, ec) == 0) return FormatError(path + ": file is empty");
  const std::string head = ReadFileHead(path, 128);
  if (head.rfind(std::string("PQTTTR\0\0", 8), 0) == 0)
    return FormatError(
        path + ": is a PicoQuant PTU photon stream, not histograms (use `umbra convert` with --plan)");
  if (head.rfind("MATLAB", 0) == 0) return DetectMatFormat(path);
  if (IsMatV73(path) || head.rfind("\x89HDF", 0) == 0) {
    UMBRA_ASSIGN_OR_RETURN(h5::File f, h5::File::OpenReadOnly(path));
    if (f.Has("H"))  // native: Umbra's root attributes (format 2) or /umbra group (format 1)
      return std::string(f.HasAttribute("/", internal::kUmbraAttribute) || f.IsGroup("umbra") ? "native"
                                                                                              : "tal");
    // MATLAB v7.3 files are HDF5 too (normally behind a 512-byte "MATLAB 7.3" header).
    if (f.Has("rect_data")) return std::string("lct_mat");
    if (f.IsGroup("dataset")) return std::string("phasor_mat");
    if (f.Has("data") && f.Has("cameraGridPositions")) return std::string("zaragoza");
    return FormatError(path +
                       ": HDF5 file is not a known capture (no dataset 'H' (tal/native) or 'data' with "
                       "'cameraGridPositions' (Zaragoza))");
  }
  return FormatError(path + ": unknown capture format (expected HDF5 (.h5/.hdf5) or MATLAB .mat)");
}

std::vector<std::string> CaptureInputFiles(const std::string& path) {
  std::error_code ec;
  const fs::path p(path);
  const fs::path folder =
      fs::is_directory(p, ec) ? p : (p.parent_path().empty() ? fs::path(".") : p.parent_path());
  std::vector<std::string> files = {path};
  if (!IsGalvoFolder(folder)) return files;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    if (entry.is_regular_file(ec)) files.push_back(entry.path().string());
  return files;
}

Result<Capture> ReadCapture(const std::string& path, const CaptureReadOptions& options) {
  UMBRA_RETURN_IF_ERROR(options.Validate());
  UMBRA_ASSIGN_OR_RETURN(std::string format, DetectCaptureFormat(path));
  if (options.bin_width_ps > 0 && (format == "native" || format == "tal" || format == "zaragoza"))
    return InvalidArgumentError(path +
                                ": the file stores its own bin width; a bin width option applies to .mat "
                                "captures only");
  if (!options.length_unit.empty() && format != "phasor_mat")
    return InvalidArgumentError(path + ": a length unit option applies to phasor-field .mat captures only");
  Result<Capture> result = [&]() -> Result<Capture> {
    if (format == "native" || format == "tal" || format == "zaragoza") {
      UMBRA_ASSIGN_OR_RETURN(h5::File f, h5::File::OpenReadOnly(path));
      return format == "zaragoza" ? internal::ReadZaragozaCapture(f) : internal::ReadTalCapture(f);
    }
    if (format == "lct_mat") return internal::ReadLctCapture(path, options);
    if (format == "phasor_mat") return internal::ReadPhasorCapture(path, options);
    const bool folder = fs::is_directory(path);
    const fs::path dir = folder ? fs::path(path) : fs::path(path).parent_path();
    const std::string counts = folder ? (dir / "data_tuan.mat").string() : path;
    return internal::ReadGalvoCapture(dir.empty() ? "." : dir.string(), counts, options);
  }();
  if (!result.ok()) return result;
  // Every reader hands back a consistent capture; say so once, with the file's name.
  Status valid = result->Validate();
  if (!valid.ok()) return FormatError(path + ": " + valid.message());
  return result;
}

Status WriteCapture(const Capture& c, const std::string& path) { return WriteCapture(c, path, {}); }

Status WriteCapture(const Capture& c, const std::string& path, const WriteCaptureOptions& options) {
  Status valid = c.Validate();
  if (!valid.ok()) return InvalidArgumentError(path + ": " + valid.message());
  return WriteFileAtomically(path, [&](const std::string& tmp) -> Status {
    UMBRA_ASSIGN_OR_RETURN(h5::File f, h5::File::Create(tmp));
    UMBRA_RETURN_IF_ERROR(internal::WriteTalCapture(c, f, options.tal_only));
    return f.Close();
  });
}

}  // namespace umbra
