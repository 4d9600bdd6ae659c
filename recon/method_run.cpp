#include "recon/internal/method_run.h"

#include "core/thread_count.h"

namespace umbra::recon {

Result<MethodRun> MethodRun::Start(const Capture& capture, const ReconOptions& options) {
  MethodRun run;
  UMBRA_ASSIGN_OR_RETURN(run.prep, Prepare(capture, options));
  run.threads = ResolveThreadCount(options.threads);
  return run;
}

Bounds MethodRun::bounds(const ReconOptions& options) const {
  return options.volume ? *options.volume : DefaultBounds(prep);
}

Result<ConfocalCube> MethodRun::ConfocalCubeIfGrid(bool bins_pow2) const {
  if (prep.geometry.layout != ScanLayout::kConfocalGrid) return InvalidArgumentError("not confocal");
  return ToConfocalCube(prep, bins_pow2);
}

void MethodRun::Close(const std::string& method, ReconSummary* summary) const {
  if (!summary) return;
  summary->method = method;
  summary->threads = threads;
  summary->AddTiming("total", timer.Total());
  summary->used = prep.used;
}

}  // namespace umbra::recon
