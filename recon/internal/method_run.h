// What every method's Reconstruct opens and closes with: the stage timer (started before preparation, so
// "preprocess" includes it), the validated and prepared capture, the resolved thread count, and the summary
// fields all methods fill (name, threads, total time, what preparation used).
#pragma once

#include <string>

#include "core/capture.h"
#include "core/status.h"
#include "recon/internal/timer.h"
#include "recon/method.h"
#include "recon/preprocess.h"

namespace umbra::recon {

struct MethodRun {
  StageTimer timer;
  PreparedCapture prep;
  int threads = 1;

  // Starts the timer, prepares `capture` (Prepare validates it and the options) and resolves the threads.
  static Result<MethodRun> Start(const Capture& capture, const ReconOptions& options);
  // The region to reconstruct: the option, else the default of the prepared capture (DefaultBounds).
  Bounds bounds(const ReconOptions& options) const;
  // Voxels per axis of a method that samples its own grid: the option, else 64.
  static int voxels(const ReconOptions& options) { return options.voxels > 0 ? options.voxels : 64; }
  // The confocal cube of a confocal grid; an error for other layouts (methods with a confocal fast path).
  Result<ConfocalCube> ConfocalCubeIfGrid(bool bins_pow2) const;
  // Sets the summary's method, threads, "total" timing (after the method's own stages) and `used`.
  void Close(const std::string& method, ReconSummary* summary) const;
};

}  // namespace umbra::recon
