// A forward-model effect of the diagnosis (DESIGN.md sections 5 and 6): a named, parametrised extension of
// the base forward model (three-bounce transport + the capture's SensorModel). Sensor-side effects act by
// changing the SensorModel the expected counts are computed with (sim/sensor_response.h, one physics):
// a wider IRF, a timing offset, more background, afterpulses, a dead time, a gain drift over the scan.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/sensor_model.h"

namespace umbra::recon::diagnose {

struct EffectParameter {
  std::string name;  // e.g. "extra_sigma_ps"
  std::string unit;  // e.g. "ps"
  double lower = 0.0, upper = 0.0;
  // Starting values the fit tries (the best one by deviance is refined); the first is the neutral one the
  // other parameters' starts are tried with.
  std::vector<double> starts;
};

// What an effect may depend on besides its parameters.
struct EffectContext {
  double bin_width_ps = 0.0;
  int measurements = 0;
  std::vector<double> scan_position;  // per measurement: its place in the acquisition order, in [0, 1]
  std::vector<int> row;               // per measurement: its scan-grid row (y index; 0 for point lists)
};

class Effect {
 public:
  virtual ~Effect() = default;
  virtual std::string name() const = 0;  // a DESIGN.md section 6 effect name
  virtual std::vector<EffectParameter> parameters(const EffectContext& context) const = 0;
  int parameter_count(const EffectContext& context) const {
    return static_cast<int>(parameters(context).size());
  }
  // Changes `model` (the base model, or one other effects already changed) by this effect.
  virtual void Apply(std::span<const double> params, const EffectContext& context,
                     SensorModel* model) const = 0;
  // One plain sentence saying what the fitted effect means ("the recording is blurred in time ...").
  virtual std::string Describe(std::span<const double> params, const EffectContext& context) const = 0;
};

// The sensor-side effects, in the order they are tried: temporal_blur, time_offset, background,
// afterpulsing, pile_up, gain_drift (sensor_effects.cpp).
std::vector<std::unique_ptr<Effect>> MakeSensorEffects();

}  // namespace umbra::recon::diagnose
