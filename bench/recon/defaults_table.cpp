// Every real capture of ../shared/data reconstructed by every method with NO options (what `umbra
// reconstruct --method M --in C --out D` does), scored against the depths where the objects are known to be
// (docs/reconstruction.md, the data's README). Prints one markdown row per capture and method: the gate
// found, the depth window chosen, the LCT SNR, the columns with a surface (coverage of the wall grid), the
// median surface depth, and the fraction of surface pixels within 3 cm of a known object depth; and, for
// comparison, the median depth with the per-file flags the pictures used before (the paper's processing:
// 16 ps bins, a manual gate, a cropped volume).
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
  recon::ReconOptions reference;                 // the per-file flags of the earlier pictures
};

recon::ReconOptions Flags(int downsample, double gate, Bounds volume) {
  recon::ReconOptions o;
  o.downsample = downsample;
  o.gate_m = gate;
  o.volume = volume;
  return o;
}

struct Surface {
  std::vector<float> z;  // sorted surface depths
  double coverage = 0;
  double median() const { return z.empty() ? NAN : z[z.size() / 2]; }
};

Result<Surface> Run(const std::string& name, const Capture& capture, const recon::ReconOptions& options,
                    recon::ReconSummary* summary, Volume* volume_out) {
  UMBRA_ASSIGN_OR_RETURN(auto method, recon::MakeMethod(name));
  UMBRA_ASSIGN_OR_RETURN(Volume volume, method->Reconstruct(capture, options, summary));
  const recon::DepthMap depth = recon::ExtractDepthMap(volume, recon::SurfaceOptions{});
  Surface s;
  for (float v : depth.depth.pixels)
    if (!std::isnan(v)) s.z.push_back(v);
  std::sort(s.z.begin(), s.z.end());
  s.coverage = static_cast<double>(s.z.size()) / depth.depth.pixels.size();
  if (volume_out) *volume_out = std::move(volume);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string data = argc > 1 ? argv[1] : UMBRA_DEFAULT_SHARED_DATA;
  const std::vector<Case> cases = {
      {"lct/data_exit_sign.mat", "tuning", {{0.77, 0.86}}, Flags(4, 0.72, {-0.4, 0.4, -0.4, 0.4, 0.5, 1.1})},
      {"galvo-nonconfocal",
       "tuning",
       {{1.30, 1.35}, {1.50, 1.60}},
       Flags(1, 0.4, {-1.0, 0.5, -0.9, 0.9, 0.8, 1.8})},
      // The S (tilted) at 0.60-0.68 m with the paper's processing, the U at about 1.05 m.
      {"lct/data_s_u.mat",
       "held out",
       {{0.58, 0.70}, {1.00, 1.10}},
       Flags(4, 0.72, {-0.35, 0.35, -0.35, 0.35, 0.4, 1.2})},
      {"lct/data_resolution_chart_40cm.mat",
       "held out",
       {{0.39, 0.42}},
       Flags(4, 0.6, {-0.2, 0.2, -0.2, 0.2, 0.3, 0.6})},
  };
  std::printf(
      "| capture | role | method | gate m | depth window m | lct snr | coverage | median depth m | "
      "known m | on object | median with flags m | s |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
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
      recon::ReconSummary summary;
      Volume volume;
      const auto start = std::chrono::steady_clock::now();
      auto surface = Run(name, *capture, recon::ReconOptions{}, &summary, &volume);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (!surface.ok()) {
        std::printf("| %s | %s | %s | error: %s |\n", c.file, c.role, name.c_str(),
                    surface.status().message().c_str());
        continue;
      }
      auto flagged = Run(name, *capture, c.reference, nullptr, nullptr);
      int on = 0;
      for (float v : surface->z)
        for (const auto& [a, b] : c.known)
          if (v >= a - 0.03 && v <= b + 0.03) {
            ++on;
            break;
          }
      const auto& used = summary.used;
      const double gate = used.contains("gate_m") ? used["gate_m"].get<double>() : 0.0;
      const std::string snr = summary.parameters.contains("snr") && name == "lct"
                                  ? std::to_string(summary.parameters["snr"].get<double>()).substr(0, 5)
                                  : "-";
      std::printf("| %s | %s | %s | %.3f | %.2f-%.2f | %s | %.2f | %.3f | %s | %.2f | %.3f | %.1f |\n",
                  c.file, c.role, name.c_str(), gate, volume.z.front(), volume.z.back(), snr.c_str(),
                  surface->coverage, surface->median(), known.c_str(),
                  surface->z.empty() ? 0.0 : static_cast<double>(on) / surface->z.size(),
                  flagged.ok() ? flagged->median() : NAN, seconds);
      std::fflush(stdout);
    }
  }
  return 0;
}
