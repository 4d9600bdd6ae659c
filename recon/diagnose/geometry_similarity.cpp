// geometry_error as a similarity transform of the galvo mapping: the wall points (laser and sensor) are
// where the nominal ones land after a rotation by an angle and a scaling about their centroid in the wall
// plane, and a shift. A galvo whose angle-per-volt is off scales the grid, one mounted rotated about its
// optical axis rotates it, a constant angle offset shifts it. Modelled by re-rendering (effect.h).
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>

#include "recon/diagnose/effect.h"

namespace umbra::recon::diagnose {
namespace {

class GeometrySimilarity final : public Effect {
 public:
  std::string name() const override { return "geometry_error"; }
  std::string variant() const override { return "similarity"; }
  bool tried_by_default() const override { return false; }  // trades with other effects (effect.h)
  std::vector<EffectParameter> parameters(const EffectContext&) const override {
    return {{"shift_x_mm", "mm", -250.0, 250.0, {0.0, -50.0, 50.0}},
            {"shift_y_mm", "mm", -250.0, 250.0, {0.0, -50.0, 50.0}},
            {"scale_change_percent", "%", -30.0, 30.0, {0.0, -5.0, 5.0}},
            {"rotation_deg", "deg", -30.0, 30.0, {0.0, -4.0, 4.0}}};
  }
  bool changes_transport() const override { return true; }
  void ApplyToScene(std::span<const double> p, RenderScene* scene) const override {
    ScanGeometry& g = scene->geometry;
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (const auto* points : {&g.laser_points, &g.sensor_points})
      for (const Eigen::Vector3d& q : *points) centre += q.head<2>();
    centre /= static_cast<double>(g.laser_points.size() + g.sensor_points.size());
    const double angle = p[3] * M_PI / 180.0;
    const Eigen::Matrix2d map = (1.0 + 0.01 * p[2]) * Eigen::Rotation2Dd(angle).toRotationMatrix();
    const Eigen::Vector2d shift(p[0] * 1e-3, p[1] * 1e-3);
    for (auto* points : {&g.laser_points, &g.sensor_points})
      for (Eigen::Vector3d& q : *points) q.head<2>() = centre + map * (q.head<2>() - centre) + shift;
  }
  std::string Describe(std::span<const double> p, const EffectContext&) const override {
    return fmt::format(
        "the wall points are a similarity transform of the nominal ones: scaled by {:+.1f} %, rotated by "
        "{:.2f} deg and shifted by {:.1f} mm in x and {:.1f} mm in y (a galvo mapping off in gain, "
        "orientation and offset), modelled by re-rendering the scene at those points",
        p[2], p[3], p[0], p[1]);
  }
};

}  // namespace

std::unique_ptr<Effect> MakeGeometrySimilarity() { return std::make_unique<GeometrySimilarity>(); }

}  // namespace umbra::recon::diagnose
