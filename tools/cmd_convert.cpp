// `umbra convert IN OUT`: any supported capture (or a PTU photon stream with its scan plan) into the
// native HDF5 (docs/contracts.md; tal's reader opens it), or with --to tal|lct-mat into another lab's format.
#include <fmt/format.h>

#include <filesystem>
#include <optional>

#include "acquisition/ptu_capture.h"
#include "acquisition/ptu_file.h"
#include "core/capture_io.h"
#include "core/capture_summary.h"
#include "core/file_paths.h"
#include "tools/calibrated_capture.h"
#include "tools/command.h"
#include "tools/option_checks.h"

namespace umbra::tools {
namespace {

class ConvertCommand : public Command {
 public:
  void Setup(CLI::App& sub) override {
    sub.add_option("input", input_,
                   "capture: .h5 (native, tal, Zaragoza), .mat (LCT, phasor field), the galvo "
                   "folder, or a PTU file")
        ->required();
    sub.add_option("output", output_, "capture to write (native HDF5 unless --to says otherwise)")
        ->required();
    sub.add_option("--to", to_,
                   "native (tal opens it), tal (no Umbra attributes) or lct-mat (O'Toole 2018 .mat)")
        ->check(CLI::IsMember({"native", "tal", "lct-mat"}));
    sub.add_option("--bin-width-ps", read_options_.bin_width_ps,
                   "bin width of a .mat capture that does not store it (LCT default: 4 ps)")
        ->check(NonNegativeReal());
    sub.add_option("--length-unit", read_options_.length_unit,
                   "unit of a phasor-field .mat (default: detect)")
        ->check(CLI::IsMember({"m", "cm"}));
    sub.add_option("--plan", plan_, "scan plan JSON of a PTU recording");
    sub.add_option(
        "--calibration", calibration_,
        "cal.json of `umbra calibrate`: its sensor model travels with the capture (raw counts kept; "
        "reconstruction applies it), the time axis is aligned to the wall (time_zero_ps) and the wall "
        "points come from the galvo fit (geometry)");
    sub.add_flag("--tal-only", write_options_.tal_only,
                 "--to tal: tal's datasets without Umbra's attributes (a file as tal writes it); drops "
                 "Umbra's extras (docs/formats.md)");
    AddForceFlag(sub, &force_);
  }

  Status Run(const CommonFlags& flags) override {
    // Fail before the (possibly long) read when the output cannot be written or would replace an input.
    std::vector<NamedPath> inputs = {{plan_, "--plan"}};
    for (const std::string& f : CaptureInputFiles(input_)) inputs.push_back({f, "input"});
    UMBRA_RETURN_IF_ERROR(CheckOutputPaths(inputs, {{output_, "output"}}));
    UMBRA_RETURN_IF_ERROR(CheckNotOverwriting({{output_, "output"}}, force_));
    const std::filesystem::path out_dir = std::filesystem::path(output_).parent_path();
    std::error_code ec;
    if (!out_dir.empty() && !std::filesystem::is_directory(out_dir, ec))
      return NotFoundError(output_ + ": folder '" + out_dir.string() + "' does not exist");
    // The calibration is read first: a bad file costs no conversion.
    std::optional<CalibrationFile> calibration;
    if (!calibration_.empty()) {
      UMBRA_ASSIGN_OR_RETURN(calibration, ReadCalibrationFile(calibration_));
    }
    Capture capture;
    std::string format;
    if (acquisition::IsPtuFile(input_)) {
      if (read_options_.bin_width_ps > 0 || !read_options_.length_unit.empty())
        return InvalidArgumentError(input_ +
                                    ": --bin-width-ps and --length-unit do not apply to PTU files (the "
                                    "scan plan sets the bins)");
      UMBRA_ASSIGN_OR_RETURN(capture, acquisition::PtuToCapture(input_, plan_));
      format = "ptu";
    } else {
      if (!plan_.empty()) return InvalidArgumentError(input_ + ": --plan applies to PTU photon streams only");
      UMBRA_ASSIGN_OR_RETURN(format, DetectCaptureFormat(input_));
      UMBRA_ASSIGN_OR_RETURN(capture, ReadCapture(input_, read_options_));
    }
    if (calibration) UMBRA_RETURN_IF_ERROR(ApplyCalibration(*calibration, &capture));
    if (to_ == "tal") write_options_.tal_only = true;
    if (to_ == "lct-mat" && write_options_.tal_only)
      return InvalidArgumentError("--tal-only and --to lct-mat: choose one output format");
    if (to_ == "lct-mat")
      UMBRA_RETURN_IF_ERROR(WriteLctMat(capture, output_));
    else
      UMBRA_RETURN_IF_ERROR(WriteCapture(capture, output_, write_options_));
    nlohmann::json summary = {{"input", input_},
                              {"input_format", format},
                              {"output", output_},
                              {"output_format", to_ == "lct-mat"          ? "lct_mat"
                                                : write_options_.tal_only ? "tal"
                                                                          : "native"},
                              {"bytes_written", std::filesystem::file_size(output_, ec)}};
    summary.update(SummarizeCapture(capture));
    summary.erase("provenance");
    PrintSummary(summary, flags);
    return Status::Ok();
  }

 private:
  std::string input_, output_, plan_, calibration_, to_ = "native";
  bool force_ = false;
  CaptureReadOptions read_options_;
  WriteCaptureOptions write_options_;
};

}  // namespace
std::unique_ptr<Command> MakeConvertCommand() { return std::make_unique<ConvertCommand>(); }
}  // namespace umbra::tools
