// `umbra convert IN OUT`: any supported capture (or a PTU photon stream with its scan plan) into the
// native HDF5 (docs/contracts.md), or with --tal-only into a file tal's reader accepts.
#include <fmt/format.h>

#include <filesystem>

#include "acquisition/ptu_capture.h"
#include "acquisition/ptu_file.h"
#include "core/capture_io.h"
#include "core/capture_summary.h"
#include "core/file_paths.h"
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
    sub.add_option("output", output_, "native HDF5 capture to write")->required();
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
        "reconstruction applies it)");
    sub.add_flag("--tal-only", write_options_.tal_only,
                 "write only tal's datasets (no /umbra group) so tal's Python reader opens the file; drops "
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
    if (!calibration_.empty()) UMBRA_RETURN_IF_ERROR(AttachCalibration(calibration_, &capture));
    UMBRA_RETURN_IF_ERROR(WriteCapture(capture, output_, write_options_));
    nlohmann::json summary = {{"input", input_},
                              {"input_format", format},
                              {"output", output_},
                              {"output_format", write_options_.tal_only ? "tal" : "native"},
                              {"bytes_written", std::filesystem::file_size(output_, ec)}};
    summary.update(SummarizeCapture(capture));
    summary.erase("provenance");
    PrintSummary(summary, flags);
    return Status::Ok();
  }

 private:
  // The calibration's sensor model, its per-point parts checked against the capture's points.
  static Status AttachCalibration(const std::string& path, Capture* capture) {
    UMBRA_ASSIGN_OR_RETURN(const SensorModel model, ReadSensorModelFile(path));
    const size_t points = static_cast<size_t>(capture->num_measurements());
    for (const auto& [name, values] :
         {std::pair{"gain", &model.gain}, {"time_offset_ps", &model.time_offset_ps}})
      if (!values->empty() && values->size() != points)
        return InvalidArgumentError(fmt::format("{}: {} has {} values for a capture of {} points", path, name,
                                                values->size(), points));
    capture->sensor_model = model;
    return Status::Ok();
  }

  std::string input_, output_, plan_, calibration_;
  bool force_ = false;
  CaptureReadOptions read_options_;
  WriteCaptureOptions write_options_;
};

}  // namespace
std::unique_ptr<Command> MakeConvertCommand() { return std::make_unique<ConvertCommand>(); }
}  // namespace umbra::tools
