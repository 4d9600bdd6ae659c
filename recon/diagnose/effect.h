// A forward-model effect of the diagnosis (DESIGN.md sections 5 and 6): a named, parametrised extension of
// the base forward model (three-bounce transport + the capture's SensorModel). Sensor-side effects act by
// changing the SensorModel the expected counts are computed with (sim/sensor_response.h, one physics):
// a wider IRF, a timing offset, more background, afterpulses, a dead time, a gain drift over the scan.
// Transport effects change what is rendered and say so by changes_transport(): either the scene (the mesh,
// its material, the wall points; the fit re-renders it through sim's transient renderer for their
// parameters) or, for a term linear in a weight, by adding a component rendered once (interreflections,
// from sim's path tracer). An effect instance serves one capture (it may keep what it rendered).
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/scan_geometry.h"
#include "core/sensor_model.h"
#include "core/status.h"
#include "core/time_axis.h"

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
  // Per measurement: its scan position less what an albedo pattern over the wall explains (albedo.h); empty
  // where the capture holds no acquisition order (then nothing distinguishes drift from space).
  std::vector<double> scan_drift;
};

// What the transport is rendered from: the scene mesh (with its material) and the capture's wall points.
struct RenderScene {
  Mesh mesh;
  ScanGeometry geometry;
};

class Effect {
 public:
  virtual ~Effect() = default;
  virtual std::string name() const = 0;  // a DESIGN.md section 6 effect name
  // Which form of the effect, where one name has several (temporal_blur: "gaussian", "box", ...); empty
  // otherwise. At most one variant of a name is accepted.
  virtual std::string variant() const { return ""; }
  virtual std::vector<EffectParameter> parameters(const EffectContext& context) const = 0;
  // Whether the diagnosis tries the effect when no effects are named (DiagnoseOptions::effects). The
  // flexible forms (a time offset per point, a similarity of the wall points) are not: with a parameter per
  // point, or ones that trade with the spatial shape of other effects, they buy a share of any residual
  // the base model leaves (a concealed glossy lobe, a shifted wall, pile-up) and would be named beside or
  // instead of it. They are tried where asked for by name.
  virtual bool tried_by_default() const { return true; }
  // Why the effect cannot be tested on this capture (empty: it can); such an effect is not tried.
  virtual std::string Untestable(const EffectContext& /*context*/) const { return ""; }
  int parameter_count(const EffectContext& context) const {
    return static_cast<int>(parameters(context).size());
  }
  // Changes `model` (the base model, or one other effects already changed) by this effect; sensor-side
  // effects override it.
  virtual void Apply(std::span<const double> /*params*/, const EffectContext& /*context*/,
                     SensorModel* /*model*/) const {}
  // Whether the effect changes the rendered transport (then ApplyToScene does, and the fit re-renders).
  virtual bool changes_transport() const { return false; }
  // Whether ApplyToScene changes the scene (then the fit re-renders it; else only AddToTransport acts).
  virtual bool changes_scene() const { return changes_transport(); }
  // A scene effect absent at w = 0 whose transport is linear in its parameter w, T(p) = (1 - w) T(absent)
  // + w T(p with w = 1), returns the index of w (the fit then renders the two ends once and combines
  // them); -1: none.
  virtual int linear_weight() const { return -1; }
  // Changes the scene the transport is rendered from (the nominal one, or one other effects changed).
  virtual void ApplyToScene(std::span<const double> /*params*/, RenderScene* /*scene*/) const {}
  // Adds the effect's own transport term for `params` to `transport` (unit scale, measurement-major on
  // `time`), rendered from the `nominal` scene.
  virtual Status AddToTransport(std::span<const double> /*params*/, const RenderScene& /*nominal*/,
                                const TimeAxis& /*time*/, std::vector<double>* /*transport*/) const {
    return Status::Ok();
  }
  // One plain sentence saying what the fitted effect means ("the recording is blurred in time ...").
  virtual std::string Describe(std::span<const double> params, const EffectContext& context) const = 0;
};

// The sensor-side effects, in the order they are tried: temporal_blur (gaussian, exponential_tail, box,
// tail_fraction), time_offset (global, per_row, per_point: not tried by default), background, afterpulsing,
// pile_up, gain_drift (sensor_effects.cpp).
std::vector<std::unique_ptr<Effect>> MakeSensorEffects();

// The transport effects, in the order they are tried: geometry_error, non_lambertian, interreflection
// (transport_effects.cpp).
std::vector<std::unique_ptr<Effect>> MakeTransportEffects();

// geometry_error as a similarity transform of the wall points (shift, scale, rotation in the wall plane;
// geometry_similarity.cpp), tried after the shift where asked for (not tried by default).
std::unique_ptr<Effect> MakeGeometrySimilarity();

}  // namespace umbra::recon::diagnose
