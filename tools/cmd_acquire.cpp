// `umbra acquire --scanner CONN --tagger CONN --plan PLAN.json --out C.h5 [--detect-scanner CONN]
//  [--ptu raw.ptu] [--resume]`
#include <fmt/format.h>
#include <csignal>
#include <optional>

#include "acquisition/scan_plan.h"
#include "acquisition/scan_session.h"
#include "core/capture_io.h"
#include "core/file_paths.h"
#include "drivers/registry.h"
#include "tools/calibrated_capture.h"
#include "tools/command.h"
#include "tools/progress.h"

namespace umbra::tools {
namespace {

std::atomic<bool> g_interrupted{false};
void OnInterrupt(int) { g_interrupted.store(true); }

class AcquireCommand : public Command {
 public:
  void Setup(CLI::App& sub) override {
    sub.add_option("--scanner", scanner_, "galvo connection string (sim, serial:...)")->required();
    sub.add_option("--tagger", tagger_,
                   "time tagger connection string (sim:scene=..., usb:..., picoquant:...)")
        ->required();
    sub.description(
        "Run a scan: point the galvo at every wall point of the plan, record the tagger and write the "
        "capture "
        "(a journal keeps every finished point; --resume continues).\n"
        "Scan plan keys (JSON object; examples/plan.json): mode (\"confocal\" | \"nonconfocal\"), grid [N, "
        "M], wall_size_m, order (\"serpentine\" | \"raster\"), dwell_s or photons_per_point, bins, "
        "bin_width_ps; optional: laser_grid [N, M] (non-confocal), repeats, region_of_interest, points_from "
        "(\"marker\" | \"dwell\" | \"photons\"), marker_mask, channel, window_start_ps "
        "(docs/acquisition.md)");
    sub.add_option("--plan", plan_path_, "scan plan JSON (keys above)")->required();
    sub.add_option("--detect-scanner", detect_scanner_,
                   "non-confocal plans: the galvo that points the SPAD (sim,role=detect; serial:...)");
    sub.add_option("--out", options_.out_path, "native HDF5 capture to write")->required();
    sub.add_option("--ptu", options_.ptu_path, "also write the raw records to this PTU file");
    sub.add_option(
        "--calibration", calibration_path_,
        "cal.json of `umbra calibrate`: store its sensor model, align the time axis, use its geometry");
    sub.add_flag("--resume", options_.resume, "continue an interrupted scan from its journal");
    sub.add_option("--journal", options_.journal_path, "journal path (default: OUT.journal)");
    sub.add_option("--max-retries", options_.faults.max_retries, "attempts per point after a transient fault")
        ->capture_default_str();
    sub.add_option("--sync-timeout", options_.sync_timeout_s, "seconds without records before sync is lost")
        ->capture_default_str();
    sub.add_option("--marker-channel", options_.marker_channel, "marker input the scanner triggers (1..4)")
        ->capture_default_str();
    sub.add_option(
           "--time-origin", time_origin_,
           "dtime 0 is the laser sync (sync: wall legs in the time axis) or the wall (wall); default: wall "
           "for the simulated tagger, sync otherwise")
        ->check(CLI::IsMember({"sync", "wall"}));
    sub.add_option("--mode", mode_,
                   "tagger mode: t3 (dtime histograms) or t2 (timetags; photon time since the latest sync)")
        ->check(CLI::IsMember({"t2", "t3"}))
        ->capture_default_str();
    sub.add_option("--sync-divider", config_.sync_divider,
                   "record every Nth laser sync (1, 2, 4, ...; fast lasers need it on some taggers)")
        ->capture_default_str();
    sub.add_option("--binning", config_.binning, "T3: dtime unit = base resolution x 2^binning")
        ->capture_default_str();
  }

  Status Run(const CommonFlags& flags) override {
    UMBRA_RETURN_IF_ERROR(CheckOutputPaths(
        {{plan_path_, "--plan"}},
        {{options_.out_path, "--out"}, {options_.ptu_path, "--ptu"}, {options_.journal(), "--journal"}}));
    UMBRA_ASSIGN_OR_RETURN(const acquisition::ScanPlan plan, acquisition::ReadScanPlan(plan_path_));
    std::optional<CalibrationFile> calibration;
    if (!calibration_path_.empty()) {
      UMBRA_ASSIGN_OR_RETURN(calibration, ReadCalibrationFile(calibration_path_));
    }
    UMBRA_ASSIGN_OR_RETURN(drivers::DeviceContext context, drivers::MakeDeviceContext(tagger_));
    const bool sim_tagger = tagger_.rfind("sim", 0) == 0;
    options_.time_includes_wall_legs = time_origin_.empty() ? !sim_tagger : time_origin_ == "sync";
    UMBRA_ASSIGN_OR_RETURN(auto scanner, drivers::OpenGalvo(scanner_, context));
    std::unique_ptr<drivers::GalvoScanner> detect;
    if (!detect_scanner_.empty()) {
      UMBRA_ASSIGN_OR_RETURN(detect, drivers::OpenGalvo(detect_scanner_, context));
      options_.detection_scanner = detect.get();
    }
    UMBRA_ASSIGN_OR_RETURN(auto tagger, drivers::OpenTagger(tagger_, context));
    config_.mode = mode_ == "t2" ? drivers::TaggerMode::kT2 : drivers::TaggerMode::kT3;
    UMBRA_RETURN_IF_ERROR(tagger->Configure(config_));
    options_.provenance["command"] = {{"scanner", scanner_},
                                      {"tagger", tagger_},
                                      {"plan_file", plan_path_},
                                      {"mode", mode_},
                                      {"sync_divider", config_.sync_divider},
                                      {"binning", config_.binning}};
    if (detect) options_.provenance["command"]["detect_scanner"] = detect_scanner_;
    options_.cancel = &g_interrupted;
    std::signal(SIGINT, OnInterrupt);

    Progress progress("acquire", plan.num_steps(), flags.progress_silenced());
    auto summary = acquisition::RunScanSession(
        *scanner, *tagger, plan, options_, *context.GetClock(), [&](const acquisition::ScanProgress& p) {
          progress.Update(p.steps_done, fmt::format("{:.3g} counts/s", p.count_rate_hz));
        });
    progress.Finish();
    std::signal(SIGINT, SIG_DFL);
    if (!summary.ok()) return summary.status();
    if (!summary->complete)
      return Status(
          StatusCode::kIoError,
          fmt::format("scan stopped after {} of {} points; they are kept in {} (continue with --resume)",
                      summary->steps_done, summary->steps_total, options_.journal()));
    if (calibration) {
      // The session wrote the raw capture; it is rewritten (atomically) with the calibration applied.
      UMBRA_ASSIGN_OR_RETURN(Capture capture, ReadCapture(options_.out_path));
      const Status applied = ApplyCalibration(*calibration, &capture);
      if (!applied.ok())
        return Status(applied.code(), applied.message() + fmt::format(" ({} keeps the uncalibrated capture)",
                                                                      options_.out_path));
      UMBRA_RETURN_IF_ERROR(WriteCapture(capture, options_.out_path));
    }
    PrintSummary({{"out", options_.out_path},
                  {"points", summary->steps_done},
                  {"points_resumed", summary->steps_resumed},
                  {"photons", summary->photons},
                  {"retries", summary->retries},
                  {"faults", summary->faults},
                  {"seconds", summary->seconds},
                  {"scanner", scanner->Describe()},
                  {"tagger", tagger->Describe()}},
                 flags);
    return Status::Ok();
  }

 private:
  std::string scanner_, detect_scanner_, tagger_, plan_path_, time_origin_, mode_ = "t3", calibration_path_;
  drivers::TaggerConfig config_;
  acquisition::ScanSessionOptions options_;
};

}  // namespace

std::unique_ptr<Command> MakeAcquireCommand() { return std::make_unique<AcquireCommand>(); }

}  // namespace umbra::tools
