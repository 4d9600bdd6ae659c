// What real calibration recordings hold, the sizes calibration_eval's simulated recordings are given
// (docs/calibration.md): the counts of a measured IRF, the per-point direct returns of real captures (the
// per-point time zero's recording) and the background in their bins before the direct return, and the
// acquisition times in the PTU headers.
//   recording_sizes ../shared/data
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "acquisition/ptu_file.h"
#include "calibration/recordings.h"
#include "core/capture_io.h"
#include "core/median.h"
#include "core/units.h"

namespace {

using namespace umbra;

// Per point: the counts of the direct return (bins [0, direct_bins) of a rectified LCT capture, else the
// maximum's bin +-2) and the mean counts per bin before it (where the capture has bins before it).
void DirectReturns(const std::string& path, int direct_bins) {
  auto c = ReadCapture(path);
  if (!c.ok()) {
    std::printf("%s: %s\n", path.c_str(), c.status().message().c_str());
    return;
  }
  const int n = c->time.bins;
  std::vector<double> direct, before;
  for (int m = 0; m < c->num_measurements(); ++m) {
    const auto h = c->histogram(m);
    const int peak = static_cast<int>(std::max_element(h.begin(), h.end()) - h.begin());
    const int from = direct_bins > 0 ? 0 : std::max(0, peak - 2);
    const int to = direct_bins > 0 ? std::min(n, direct_bins) : std::min(n, peak + 3);
    double d = 0;
    for (int b = from; b < to; ++b) d += h[b];
    direct.push_back(d);
    if (direct_bins == 0 && peak > 20) {
      double s = 0;
      for (int b = 0; b < peak - 10; ++b) s += h[b];
      before.push_back(s / (peak - 10));
    }
  }
  std::printf("%s: %zu points, %g ps bins; direct return per point: median %.3g, min %.3g, max %.3g counts\n",
              path.c_str(), direct.size(), SecondsToPicoseconds(c->time.bin_width_s), Median(direct),
              *std::min_element(direct.begin(), direct.end()),
              *std::max_element(direct.begin(), direct.end()));
  if (!before.empty())
    std::printf("  before the direct return (dark counts + ambient): median %.4g counts per bin and point\n",
                Median(before));
}

void PtuHeader(const std::string& path) {
  auto reader = acquisition::PtuReader::Open(path);
  if (!reader.ok()) {
    std::printf("%s: %s\n", path.c_str(), reader.status().message().c_str());
    return;
  }
  const acquisition::PtuInfo& info = (*reader)->info();
  const auto ms = info.header.GetInt(path, "MeasDesc_AcquisitionTime");
  const auto stopped = info.header.GetInt(path, "TTResult_StopAfter");
  std::printf("%s: %s, %llu records, acquisition time %s ms (stopped after %s ms)\n", path.c_str(),
              info.is_t3() ? "T3" : "T2", static_cast<unsigned long long>(info.num_records),
              ms.ok() ? std::to_string(*ms).c_str() : "?",
              stopped.ok() ? std::to_string(*stopped).c_str() : "?");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return std::fprintf(stderr, "usage: recording_sizes SHARED_DATA_FOLDER\n"), 2;
  const std::string data = argv[1];
  const std::string jitter = data + "/irf/jitter.mat";
  auto irf = calibration::ReadIrfHistogram(jitter);
  if (irf.ok()) {
    double total = 0, peak = 0;
    for (double c : irf->counts) total += c, peak = std::max(peak, c);
    std::printf("%s: %.4g counts in the response window (peak bin %.0f)\n", jitter.c_str(), total, peak);
  } else {
    std::printf("%s: %s\n", jitter.c_str(), irf.status().message().c_str());
  }
  // The LCT captures are rectified: the direct return fills the first ~600 bins (2.4 ns).
  for (const char* name : {"data_s_u", "data_exit_sign", "data_resolution_chart_40cm"})
    DirectReturns(data + "/lct/" + name + ".mat", 600);
  DirectReturns(data + "/galvo-nonconfocal", 0);
  for (const char* name : {"hydraharp_v2_t3.ptu", "picoharp300_t2.ptu"})
    PtuHeader(data + "/picoquant/" + name);
  return 0;
}
