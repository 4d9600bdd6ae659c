// The transport effects: each changes the scene the transport is rendered from (effect.h: ApplyToScene), so
// the diagnosis models them by re-rendering with sim's transient renderer (one physics).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "recon/diagnose/effect.h"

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
// (2 pi) cos^n(half angle) (core/mesh.h), fitted weight ks and exponent n.
class NonLambertian final : public Effect {
 public:
  std::string name() const override { return "non_lambertian"; }
  std::vector<EffectParameter> parameters(const EffectContext&) const override {
    return {{"specular", "", 0.0, 1.0, {0.0, 0.2, 0.5}}, {"shininess", "", 1.0, 1000.0, {20.0, 5.0, 80.0}}};
  }
  bool changes_transport() const override { return true; }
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

}  // namespace

std::vector<std::unique_ptr<Effect>> MakeTransportEffects() {
  std::vector<std::unique_ptr<Effect>> e;
  e.push_back(std::make_unique<GeometryError>());
  e.push_back(std::make_unique<NonLambertian>());
  return e;
}

}  // namespace umbra::recon::diagnose
