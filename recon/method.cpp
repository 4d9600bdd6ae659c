#include "recon/method.h"

#include <fmt/format.h>

#include "recon/backprojection.h"
#include "recon/fk.h"
#include "recon/lct.h"
#include "recon/phasor.h"
#include "recon/timer.h"

namespace umbra::recon {

Status ReconOptions::Validate() const {
  if (volume) {
    const Bounds& b = *volume;
    if (!(b.xmax > b.xmin && b.ymax > b.ymin && b.zmax > b.zmin))
      return InvalidArgumentError("volume: each max must exceed its min (xmin,xmax,ymin,ymax,zmin,zmax)");
  }
  if (voxels < 0 || voxels > 2048)
    return InvalidArgumentError(fmt::format("voxels {}: expected 1..2048", voxels));
  if (downsample < 1) return InvalidArgumentError(fmt::format("downsample {}: expected >= 1", downsample));
  if (gate_m < 0) return InvalidArgumentError("gate: must be >= 0 metres");
  if (threads < 0) return InvalidArgumentError("threads: must be >= 0");
  if (!(snr > 0)) return InvalidArgumentError("snr: must be > 0");
  if (log_sigma_voxels < 0) return InvalidArgumentError("log sigma: must be >= 0");
  if (wavelength_m < 0) return InvalidArgumentError("wavelength: must be > 0 (or 0 for the default)");
  if (!(cycles > 0)) return InvalidArgumentError("cycles: must be > 0");
  return Status::Ok();
}

nlohmann::json ReconOptions::ToJson() const {
  nlohmann::json j = {{"voxels", voxels},
                      {"downsample", downsample},
                      {"gate_m", gate_m},
                      {"auto_gate", auto_gate},
                      {"snr_from_capture", snr_from_capture},
                      {"use_sensor_model", use_sensor_model},
                      {"threads", threads}};
  if (volume)
    j["volume"] = {volume->xmin, volume->xmax, volume->ymin, volume->ymax, volume->zmin, volume->zmax};
  return j;
}

double ReconSummary::total_s() const {
  for (const auto& [stage, s] : timings_s)
    if (stage == "total") return s;
  double sum = 0;
  for (const auto& [stage, s] : timings_s) sum += s;
  return sum;
}

nlohmann::json ReconSummary::ToJson() const {
  nlohmann::json t = nlohmann::json::object();
  for (const auto& [stage, s] : timings_s) t[stage] = s;
  if (!t.contains("total")) t["total"] = total_s();
  return {{"method", method}, {"threads", threads},       {"timings_s", t},
          {"used", used},     {"parameters", parameters}, {"notes", notes}};
}

std::vector<std::string> MethodNames() { return {"bp", "fbp", "lct", "fk", "phasor"}; }

Result<std::unique_ptr<ReconstructionMethod>> MakeMethod(const std::string& name) {
  std::unique_ptr<ReconstructionMethod> m;
  if (name == "bp") m = std::make_unique<BackprojectionMethod>(/*filtered=*/false);
  if (name == "fbp") m = std::make_unique<BackprojectionMethod>(/*filtered=*/true);
  if (name == "lct") m = std::make_unique<LctMethod>();
  if (name == "fk") m = std::make_unique<FkMethod>();
  if (name == "phasor") m = std::make_unique<PhasorMethod>();
  if (!m)
    return InvalidArgumentError(
        fmt::format("unknown method '{}' (known: {})", name, fmt::join(MethodNames(), ", ")));
  return m;
}

}  // namespace umbra::recon
