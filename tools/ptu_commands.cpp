// PTU photon streams for `umbra info` and `umbra convert` (the work is in the acquisition library).

#include "acquisition/ptu_capture.h"
#include "acquisition/ptu_file.h"
#include "acquisition/ptu_stats.h"
#include "core/file_head.h"
#include "tools/command.h"

namespace umbra::tools {

bool IsPtuFile(const std::string& path) { return ReadFileHead(path, 8) == std::string("PQTTTR\0\0", 8); }

Result<nlohmann::json> DescribePtu(const std::string& path) {
  UMBRA_ASSIGN_OR_RETURN(auto reader, acquisition::PtuReader::Open(path));
  UMBRA_ASSIGN_OR_RETURN(const acquisition::PtuStats stats, acquisition::ScanPtu(*reader));
  return acquisition::PtuSummaryJson(reader->info(), stats);
}

Result<Capture> PtuToCapture(const std::string& path, const std::string& plan_path) {
  acquisition::PtuCaptureOptions options;
  if (!plan_path.empty()) {
    UMBRA_ASSIGN_OR_RETURN(options.plan, acquisition::ReadScanPlan(plan_path));
  }
  return acquisition::HistogramPtu(path, options);
}

}  // namespace umbra::tools
