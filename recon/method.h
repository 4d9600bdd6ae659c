// Reconstruction methods: a Capture in, a float32 Volume over the hidden scene out (DESIGN.md sections 1, 3).
// One small interface with an explicit factory that lists what exists (DESIGN.md section 5).
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/capture.h"
#include "core/figure_axes.h"
#include "core/progress_callback.h"
#include "core/status.h"
#include "core/volume.h"

namespace umbra::recon {

struct ReconOptions {
  // Region reconstructed, in wall coordinates (metres). Unset: the scanned wall area in x, y and in z the
  // depth window of the measured signal within the depths the time axis reaches (DefaultBounds).
  std::optional<Bounds> volume;
  // Voxels along each axis for methods that sample freely (bp, fbp: N^3; phasor: N depth planes). 0: the
  // method's default (64). lct and fk work on the scan grid and the (downsampled) time bins.
  int voxels = 0;
  int downsample = 1;   // sum this many consecutive time bins first (the LCT code sums 4 ps -> 16 ps)
  double gate_m = 0.0;  // zero every bin whose optical path (wall legs removed) is below this (direct light)
  bool auto_gate = true;         // gate_m == 0: find the direct return and its tail in the data and gate them
  bool use_sensor_model = true;  // background subtraction, pile-up (Coates), gain and offset corrections
  int threads = 0;               // 0: all the machine has

  // lct / fk: radiometric falloff compensated before inversion: diffuse targets z^4, retroreflective z^2.
  bool retroreflective = false;
  double snr = 0.8;  // lct: Wiener regularisation 1/snr (O'Toole 2018 uses 8e-1 with a unit-norm PSF)
  bool snr_from_capture = true;  // lct: measure snr from the capture's signal and noise instead (LctSnr)

  // fbp: Laplacian-of-Gaussian along z; sigma in voxels (0: plain second difference).
  double log_sigma_voxels = 1.0;

  // phasor: virtual wavelength (m of optical path; 0: 4x the wall sample spacing) and cycles of the
  // Gaussian-windowed virtual pulse (its +-3 sigma spans `cycles` wavelengths).
  double wavelength_m = 0.0;
  double cycles = 4.0;

  // Reports the method's long stages as they advance (core/progress_callback.h); empty: silent.
  ProgressCallback progress;

  // Limits Validate applies: memory (bp/fbp hold voxels^3 floats), threads, the LoG kernel's extent.
  static constexpr int kMaxVoxels = 1024;
  static constexpr int kMaxThreads = 1024;
  static constexpr double kMaxLogSigmaVoxels = 64;
  Status Validate() const;
  nlohmann::json ToJson() const;
};

// What a reconstruction did, for report.json.
struct ReconSummary {
  std::string method;
  int threads = 1;
  // Named stages ("preprocess", "transform", ...) in seconds; `total` is added by the caller or the method.
  std::vector<std::pair<std::string, double>> timings_s;
  // What was read from the capture and used: sensor model corrections, wall-leg removal, layout, paths ...
  nlohmann::json used = nlohmann::json::object();
  nlohmann::json parameters = nlohmann::json::object();  // method-specific parameters as actually applied
  std::vector<std::string> notes;
  // Top-level report.json keys of fitted methods (DESIGN.md 6: `residual`, `iterations`, ...).
  nlohmann::json fit = nlohmann::json::object();
  // The volume samples a fitted model, not noisy data (synthesis): surfaces come from it without the noise
  // floor and isolation tests (recon/surface.h NoiseFreeSurfaceOptions).
  bool noise_free_volume = false;

  void AddTiming(const std::string& stage, double seconds) { timings_s.emplace_back(stage, seconds); }
  double total_s() const;
  nlohmann::json ToJson() const;
};

// What the pictures of a reconstruction say about themselves: a title naming the capture and the method
// (e.g. "exit_sign, lct") and the view they are drawn in (core/figure_axes.h).
struct PreviewOptions {
  std::string title;
  PictureView view = PictureView::kWall;
};

class ReconstructionMethod {
 public:
  virtual ~ReconstructionMethod() = default;
  virtual std::string name() const = 0;
  // Reconstructs `capture`; the method keeps FFT plans and kernels between calls of equal size.
  virtual Result<Volume> Reconstruct(const Capture& capture, const ReconOptions& options,
                                     ReconSummary* summary) = 0;
  // Files beyond those of WriteReconstruction (e.g. synthesis: predicted.h5), written into `dir` after it.
  virtual Status WriteExtraOutputs(const std::string& dir, const PreviewOptions& previews) const {
    return Status::Ok();
  }
};

// The methods this build has, in the order `umbra reconstruct --help` lists them.
std::vector<std::string> MethodNames();
// "bp", "fbp", "lct", "fk", "phasor", "synthesis"; InvalidArgument naming the known methods otherwise.
Result<std::unique_ptr<ReconstructionMethod>> MakeMethod(const std::string& name);

}  // namespace umbra::recon
