// `umbra calibrate --kind K --in REC --out cal.json [--plot fit.png]`: estimates one part of the sensor
// model (calibration/calibrate.h lists what each kind needs and sets) and merges it into cal.json
// ({"sensor_model", "uncertainty"} with the keys of docs/contracts.md), written atomically.
#include <cstdio>
#include <filesystem>

#include "calibration/calibrate.h"
#include "tools/command.h"
#include "tools/progress.h"

namespace umbra::tools {
namespace {

class CalibrateCommand : public Command {
 public:
  void Setup(CLI::App& sub) override {
    sub.add_option("--kind", kind_, "what to calibrate")
        ->required()
        ->check(CLI::IsMember({"irf", "deadtime", "afterpulsing", "dark", "timing", "gain", "galvo"}));
    sub.add_option("--in", options_.input,
                   "recording: irf a jitter .mat, T3 PTU or capture; deadtime/afterpulsing/dark a T2 PTU "
                   "under steady light (dark: laser off); timing a capture; gain a flat-field capture")
        ->required();
    sub.add_option("--out", output_, "calibration file to write or merge into (cal.json)")->required();
    sub.add_option("--plot", plot_, "PNG of the fit over the data (log counts, residual below)");
    sub.add_option("--irf-model", irf_model_, "irf: gaussian, emg, emg2 (two tails) or table (default emg)")
        ->check(CLI::IsMember({"gaussian", "emg", "emg2", "table"}));
    sub.add_option("--channel", options_.channel, "T2 kinds: input channel (default: the busiest)")
        ->check(CLI::NonNegativeNumber);
    sub.add_option(
           "--max-reduced-chi2", options_.max_reduced_chi2,
           "T2 kinds: largest reduced chi^2 of the inter-arrival fit accepted as steady light (default 3)")
        ->check(CLI::PositiveNumber);
    sub.add_option("--mirror-separation-mm", separation_mm_,
                   "galvo: distance of the X and Y mirrors (the galvo's data sheet; held, default 0)")
        ->check(CLI::NonNegativeNumber);
    sub.add_flag("--fit-tilt", options_.galvo_fit_tilt,
                 "galvo: also fit the wall's tilt about the galvo's y axis (nearly an X offset)");
    AddForceFlag(sub, &force_);
  }

  Status Run(const CommonFlags& flags) override {
    UMBRA_ASSIGN_OR_RETURN(options_.kind, calibration::ParseCalibrationKind(kind_));
    options_.galvo_mirror_separation_m = separation_mm_ * 1e-3;
    options_.irf_model = irf_model_ == "gaussian" ? IrfModel::kGaussian
                         : irf_model_ == "table"  ? IrfModel::kTable
                         : irf_model_ == "emg2"   ? IrfModel::kEmg2
                                                  : IrfModel::kEmg;
    for (const std::string& out : {output_, plot_}) {
      const std::filesystem::path dir = std::filesystem::path(out).parent_path();
      std::error_code ec;
      if (!out.empty() && !dir.empty() && !std::filesystem::is_directory(dir, ec))
        return NotFoundError(out + ": folder '" + dir.string() + "' does not exist");
    }
    // cal.json is merged into (each kind replaces its own keys), the plot is replaced only with --force.
    UMBRA_RETURN_IF_ERROR(CheckNotOverwriting({{plot_, "--plot"}}, force_));
    if (!plot_.empty() && options_.kind == calibration::CalibrationKind::kGain)
      return InvalidArgumentError(
          "--plot: the gain calibration has no fit to draw (it is a ratio of counts)");
    if (!plot_.empty() && options_.kind == calibration::CalibrationKind::kGalvo)
      return InvalidArgumentError("--plot: the galvo calibration reports its residuals, it draws no plot");
    UMBRA_ASSIGN_OR_RETURN(const calibration::CalibrationState state,
                           calibration::ReadCalibrationState(output_));
    // The timing kind measures the wall legs with the galvo kind's wall points where cal.json has them.
    if (options_.kind == calibration::CalibrationKind::kTiming) options_.wall_geometry = state.geometry;
    StageProgress progress("calibrate " + kind_, flags.progress_silenced());
    options_.progress = progress.Callback();
    UMBRA_ASSIGN_OR_RETURN(const calibration::CalibrationPart part,
                           calibration::Calibrate(options_, state.model, state.calibrations.contains("irf")));
    for (const std::string& w : part.warnings)
      std::fprintf(stderr, "umbra calibrate: warning: %s\n", w.c_str());
    if (!plot_.empty() && part.plot) UMBRA_RETURN_IF_ERROR(calibration::WriteFitPlot(plot_, *part.plot));
    UMBRA_RETURN_IF_ERROR(calibration::MergeCalibration(output_, options_.kind, options_.input, part));
    nlohmann::json summary = {{"kind", kind_},
                              {"input", options_.input},
                              {"output", output_},
                              {"sensor_model", part.sensor_model},
                              {"uncertainty", part.uncertainty},
                              {"report", part.report}};
    if (!plot_.empty()) summary["plot"] = plot_;
    if (!part.warnings.empty()) summary["warnings"] = part.warnings;
    if (summary["sensor_model"].contains("time_offset_ps")) summary["sensor_model"].erase("time_offset_ps");
    if (summary["uncertainty"].contains("time_offset_ps")) summary["uncertainty"].erase("time_offset_ps");
    PrintSummary(summary, flags);
    return Status::Ok();
  }

 private:
  std::string kind_, output_, plot_, irf_model_ = "emg";
  double separation_mm_ = 0.0;
  bool force_ = false;
  calibration::CalibrateOptions options_;
};

}  // namespace
std::unique_ptr<Command> MakeCalibrateCommand() { return std::make_unique<CalibrateCommand>(); }
}  // namespace umbra::tools
