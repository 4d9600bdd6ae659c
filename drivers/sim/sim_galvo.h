// The simulated galvo (`sim[,settle_ms=X][,limit_deg=L][,role=laser|detect]`): moves with the step response
// of a critically damped closed-loop galvo, settling to 1e-3 of the step in settle_ms, on the bench's
// injected clock; tells the bench where the beam points once settled and posts a marker per scan point. With
// role=detect it steers the SPAD's field of view instead (non-confocal scans): the bench's sensor point.
#pragma once

#include <memory>

#include "drivers/backend.h"
#include "drivers/galvo_scanner.h"
#include "drivers/sim/sim_optical_bench.h"

namespace umbra::drivers {

enum class SimGalvoRole { kLaser, kDetect };

struct SimGalvoOptions {
  double settle_ms = 1.0;   // time to settle within 1e-3 of a step (small-step galvos: 0.2 .. 1 ms)
  double limit_deg = 20.0;  // +- optical limit on both axes
  SimGalvoRole role = SimGalvoRole::kLaser;
  Status Validate() const;
};

class SimGalvo : public GalvoScanner {
 public:
  SimGalvo(const SimGalvoOptions& options, std::shared_ptr<SimOpticalBench> bench);

  std::string Describe() const override;
  GalvoLimits limits() const override;
  Status MoveToAngles(const MirrorAngles& target) override;
  Status WaitSettled() override;
  Result<MirrorAngles> ReadPosition() override;
  Status Park() override;
  Status EmitMarker(int channel) override;

  // The mirror position at bench time t (the step response), for tests and the tagger.
  MirrorAngles PositionAt(double time_s) const;
  double settle_s() const { return options_.settle_ms * 1e-3; }

 private:
  SimGalvoOptions options_;
  std::shared_ptr<SimOpticalBench> bench_;
  MirrorAngles start_, target_;
  double move_time_s_ = 0.0;
  bool settled_ = true;
};

// The registry entry of `sim` galvos (drivers/registry.cpp).
Backend SimGalvoBackend();

}  // namespace umbra::drivers
