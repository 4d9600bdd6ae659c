#include "recon/method.h"

#include <fmt/format.h>

#include <cmath>

#include "recon/internal/backprojection.h"
#include "recon/internal/fk.h"
#include "recon/internal/lct.h"
#include "recon/internal/phasor.h"
#include "recon/internal/timer.h"
#include "recon/synthesis/synthesis_method.h"

namespace umbra::recon {

Status ReconOptions::Validate() const {
  // Every comparison is written so that NaN fails it.
  constexpr double kMaxExtentM = 1000.0;  // a hidden scene within a kilometre of the wall
  if (volume) {
    const Bounds& b = *volume;
    for (double v : {b.xmin, b.xmax, b.ymin, b.ymax, b.zmin, b.zmax})
      if (!(std::abs(v) <= kMaxExtentM))
        return InvalidArgumentError(
            fmt::format("volume: {} is not a finite coordinate within +-{} m", v, kMaxExtentM));
    if (!(b.xmax > b.xmin && b.ymax > b.ymin && b.zmax > b.zmin))
      return InvalidArgumentError("volume: each max must exceed its min (xmin,xmax,ymin,ymax,zmin,zmax)");
    if (!(b.zmax > 0))
      return InvalidArgumentError(fmt::format(
          "volume: z from {} to {} m lies entirely behind the wall (the hidden scene is at z > 0)", b.zmin,
          b.zmax));
  }
  if (voxels < 0 || voxels > kMaxVoxels)
    return InvalidArgumentError(fmt::format("voxels {}: expected 1..{}", voxels, kMaxVoxels));
  if (downsample < 1 || downsample > 65536)
    return InvalidArgumentError(fmt::format("downsample {}: expected 1..65536", downsample));
  if (!(gate_m >= 0 && gate_m <= kMaxExtentM))
    return InvalidArgumentError(fmt::format("gate {}: expected 0..{} metres", gate_m, kMaxExtentM));
  if (threads < 0 || threads > kMaxThreads)
    return InvalidArgumentError(fmt::format("threads {}: expected 0 (all) to {}", threads, kMaxThreads));
  if (!(snr > 0 && snr <= 1e12)) return InvalidArgumentError(fmt::format("snr {}: expected (0, 1e12]", snr));
  if (!(log_sigma_voxels >= 0 && log_sigma_voxels <= kMaxLogSigmaVoxels))
    return InvalidArgumentError(
        fmt::format("log sigma {}: expected 0..{} voxels", log_sigma_voxels, kMaxLogSigmaVoxels));
  if (!(wavelength_m >= 0 && wavelength_m <= kMaxExtentM))
    return InvalidArgumentError(
        fmt::format("wavelength {}: expected a positive length up to {} m (or 0 for the default)",
                    wavelength_m, kMaxExtentM));
  if (!(cycles > 0 && cycles <= 1000))
    return InvalidArgumentError(fmt::format("cycles {}: expected (0, 1000]", cycles));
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
  nlohmann::json j = {{"method", method}, {"threads", threads},       {"timings_s", t},
                      {"used", used},     {"parameters", parameters}, {"notes", notes}};
  j.update(fit);
  return j;
}

std::vector<std::string> MethodNames() { return {"bp", "fbp", "lct", "fk", "phasor", "synthesis"}; }

Result<std::unique_ptr<ReconstructionMethod>> MakeMethod(const std::string& name) {
  std::unique_ptr<ReconstructionMethod> m;
  if (name == "bp") m = std::make_unique<BackprojectionMethod>(/*filtered=*/false);
  if (name == "fbp") m = std::make_unique<BackprojectionMethod>(/*filtered=*/true);
  if (name == "lct") m = std::make_unique<LctMethod>();
  if (name == "fk") m = std::make_unique<FkMethod>();
  if (name == "phasor") m = std::make_unique<PhasorMethod>();
  if (name == "synthesis") m = std::make_unique<synthesis::SynthesisMethod>();
  if (!m)
    return InvalidArgumentError(
        fmt::format("unknown method '{}' (known: {})", name, fmt::join(MethodNames(), ", ")));
  return m;
}

}  // namespace umbra::recon
