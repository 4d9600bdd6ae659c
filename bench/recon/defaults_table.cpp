// Every real capture of ../shared/data reconstructed by every method with NO options (what `umbra
// reconstruct --method M --in C --out D` does), scored against the depths where the objects are known to be
// (docs/reconstruction.md, the data's README). Prints one markdown row per capture and method: the gate
// found, the depth window chosen, the LCT SNR, the columns with a surface (coverage of the wall grid), the
// median surface depth, and the fraction of surface pixels within 3 cm of a known object depth.
//   defaults_table [DATA_DIR]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/capture_io.h"
#include "recon/method.h"
#include "recon/surface.h"

namespace {

using namespace umbra;

struct Case {
  const char* file;
  const char* role;                              // tuned on, or kept aside until the end
  std::vector<std::pair<double, double>> known;  // depth ranges of the objects, metres
};

}  // namespace

int main(int argc, char** argv) {
  const std::string data = argc > 1 ? argv[1] : UMBRA_DEFAULT_SHARED_DATA;
  const std::vector<Case> cases = {
      {"lct/data_exit_sign.mat", "tuning", {{0.77, 0.86}}},
      {"galvo-nonconfocal", "tuning", {{1.30, 1.35}, {1.50, 1.60}}},
      {"lct/data_s_u.mat", "held out", {{0.55, 0.60}, {1.00, 1.10}}},
      {"lct/data_resolution_chart_40cm.mat", "held out", {{0.39, 0.42}}},
  };
  std::printf(
      "| capture | role | method | gate m | depth window m | lct snr | coverage | median depth m | "
      "known m | on object | s |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) {
    auto capture = ReadCapture(data + "/" + c.file);
    if (!capture.ok()) {
      std::printf("| %s | %s | - | %s |\n", c.file, c.role, capture.status().ToString().c_str());
      continue;
    }
    std::string known;
    for (const auto& [a, b] : c.known)
      known +=
          (known.empty() ? "" : ", ") + std::to_string(a).substr(0, 4) + "-" + std::to_string(b).substr(0, 4);
    for (const std::string& name : recon::MethodNames()) {
      auto method = recon::MakeMethod(name);
      if (!method.ok()) continue;
      recon::ReconSummary summary;
      const auto start = std::chrono::steady_clock::now();
      auto volume = (*method)->Reconstruct(*capture, recon::ReconOptions{}, &summary);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (!volume.ok()) {
        std::printf("| %s | %s | %s | error: %s |\n", c.file, c.role, name.c_str(),
                    volume.status().message().c_str());
        continue;
      }
      const recon::DepthMap depth = recon::ExtractDepthMap(*volume, recon::SurfaceOptions{});
      std::vector<float> z;
      for (float v : depth.depth.pixels)
        if (!std::isnan(v)) z.push_back(v);
      int on = 0;
      for (float v : z)
        for (const auto& [a, b] : c.known)
          if (v >= a - 0.03 && v <= b + 0.03) {
            ++on;
            break;
          }
      double median = NAN;
      if (!z.empty()) {
        std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
        median = z[z.size() / 2];
      }
      const auto& used = summary.used;
      const double gate = used.contains("gate_m") ? used["gate_m"].get<double>() : 0.0;
      const std::string snr = summary.parameters.contains("snr") && name == "lct"
                                  ? std::to_string(summary.parameters["snr"].get<double>()).substr(0, 5)
                                  : "-";
      std::printf("| %s | %s | %s | %.3f | %.2f-%.2f | %s | %.2f | %.3f | %s | %.2f | %.1f |\n", c.file,
                  c.role, name.c_str(), gate, volume->z.front(), volume->z.back(), snr.c_str(),
                  static_cast<double>(z.size()) / depth.depth.pixels.size(), median, known.c_str(),
                  z.empty() ? 0.0 : static_cast<double>(on) / z.size(), seconds);
      std::fflush(stdout);
    }
  }
  return 0;
}
