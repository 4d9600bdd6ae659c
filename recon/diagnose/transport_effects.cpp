// The transport effects: geometry_error and non_lambertian change the scene the transport is rendered from
// (effect.h: ApplyToScene), so the diagnosis models them by re-rendering with sim's transient renderer;
// interreflection adds the path tracer's later bounces (one physics).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numeric>
#include <optional>

#include "recon/diagnose/effect.h"
#include "sim/path_tracer.h"

namespace umbra::recon::diagnose {
namespace {

// The wall points off their nominal place: the scan grid (laser and sensor points) shifted in the wall
// plane by a constant offset, as a galvo whose mapping is off by a constant angle does at a fixed distance.
class GeometryError final : public Effect {
 public:
  std::string name() const override { return "geometry_error"; }
  std::vector<EffectParameter> parameters(const EffectContext&) const override {
    return {{"shift_x_mm", "mm", -250.0, 250.0, {0.0, -50.0, 50.0}},
            {"shift_y_mm", "mm", -250.0, 250.0, {0.0, -50.0, 50.0}}};
  }
  bool changes_transport() const override { return true; }
  void ApplyToScene(std::span<const double> p, RenderScene* scene) const override {
    const Eigen::Vector3d shift(p[0] * 1e-3, p[1] * 1e-3, 0.0);
    for (Eigen::Vector3d& q : scene->geometry.laser_points) q += shift;
    for (Eigen::Vector3d& q : scene->geometry.sensor_points) q += shift;
  }
  std::string Describe(std::span<const double> p, const EffectContext&) const override {
    return fmt::format(
        "the wall points are off their nominal place by {:.1f} mm in x and {:.1f} mm in y (a galvo mapping "
        "offset), modelled by re-rendering the scene at the shifted points",
        p[0], p[1]);
  }
};

// A glossy hidden surface: the Lambertian BRDF replaced by Blinn-Phong, (1 - ks) rho / pi + ks (n + 2) /
// (2 pi) cos^n(half angle) (core/mesh.h), fitted weight ks and exponent n. The renderer's weight of each
// element is this BRDF times a geometric factor of the element alone, so the transport is linear in ks:
// (1 - ks) times the Lambertian one plus ks times the lobe's alone (ks = 1), rendered once per exponent.
class NonLambertian final : public Effect {
 public:
  std::string name() const override { return "non_lambertian"; }
  std::vector<EffectParameter> parameters(const EffectContext&) const override {
    return {{"specular", "", 0.0, 1.0, {0.0, 0.2, 0.5}}, {"shininess", "", 1.0, 1000.0, {20.0, 5.0, 80.0}}};
  }
  bool changes_transport() const override { return true; }
  int linear_weight() const override { return 0; }
  void ApplyToScene(std::span<const double> p, RenderScene* scene) const override {
    Material& m = scene->mesh.material;
    m.brdf = BrdfModel::kBlinnPhong;
    m.specular = std::clamp(p[0], 0.0, 1.0);
    m.shininess = std::max(p[1], 1.0);
  }
  std::string Describe(std::span<const double> p, const EffectContext&) const override {
    return fmt::format(
        "the hidden surface reflects more towards the mirror direction than a Lambertian one: a glossy "
        "Blinn-Phong lobe of weight {:.2f} and exponent {:.0f}, modelled by re-rendering with that BRDF",
        p[0], p[1]);
  }
};

// Light that bounces more than once in the hidden scene (a concave scene: a corner, a bowl), which the
// three-bounce renderer leaves out: the path tracer's 4th to 6th bounces on the nominal mesh, rendered once
// and added with a fitted weight. Each further bounce scales with the albedo, so with a mesh of albedo 1
// the weight estimates the scene's albedo (1: the mesh's own albedo explains it).
class Interreflection final : public Effect {
 public:
  std::string name() const override { return "interreflection"; }
  std::vector<EffectParameter> parameters(const EffectContext&) const override {
    return {{"weight", "1", 0.0, 10.0, {0.0, 0.5, 1.0}}};
  }
  bool changes_transport() const override { return true; }
  bool changes_scene() const override { return false; }
  Status AddToTransport(std::span<const double> p, const RenderScene& nominal, const TimeAxis& time,
                        std::vector<double>* transport) const override {
    UMBRA_ASSIGN_OR_RETURN(const std::vector<double>* later, LaterBounces(nominal, time, *transport));
    if (later->size() != transport->size())
      return InternalError("diagnose: interreflection rendered on another capture");
    for (size_t i = 0; i < later->size(); ++i) (*transport)[i] += p[0] * (*later)[i];
    return Status::Ok();
  }
  std::string Describe(std::span<const double> p, const EffectContext&) const override {
    return fmt::format(
        "light that bounced more than once in the hidden scene adds {:.1f} % to the three-bounce "
        "transport: interreflections (path tracer, 4th to 6th bounce, weight {:.2f})",
        100.0 * p[0] * share_, p[0]);
  }

 private:
  static constexpr int kMaxBounces = 6;
  static constexpr std::int64_t kSamplesPerLaserPoint = 1 << 16;

  // The 4th to 6th bounces of the nominal scene (unit scale like the renderer), traced on first use; their
  // share of the `three_bounce` transport is kept for the description.
  Result<const std::vector<double>*> LaterBounces(const RenderScene& nominal, const TimeAxis& time,
                                                  const std::vector<double>& three_bounce) const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (later_) return &*later_;
    Capture render = Capture::Zeros(nominal.geometry, time);
    UMBRA_RETURN_IF_ERROR(sim::PathTraceTransients(nominal.mesh,
                                                   {.max_bounces = kMaxBounces,
                                                    .min_bounces = 4,
                                                    .samples_per_laser_point = kSamplesPerLaserPoint,
                                                    .seed = 12},
                                                   &render));
    later_.emplace(render.histograms.begin(), render.histograms.end());
    const double three = std::accumulate(three_bounce.begin(), three_bounce.end(), 0.0);
    share_ = three > 0.0 ? std::accumulate(later_->begin(), later_->end(), 0.0) / three : 0.0;
    return &*later_;
  }

  mutable std::mutex mutex_;
  mutable std::optional<std::vector<double>> later_;
  mutable double share_ = 0.0;
};

}  // namespace

std::vector<std::unique_ptr<Effect>> MakeTransportEffects() {
  std::vector<std::unique_ptr<Effect>> e;
  e.push_back(std::make_unique<GeometryError>());
  e.push_back(std::make_unique<NonLambertian>());
  e.push_back(std::make_unique<Interreflection>());
  return e;
}

}  // namespace umbra::recon::diagnose
