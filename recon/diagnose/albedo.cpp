#include "recon/diagnose/albedo.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace umbra::recon::diagnose {

AlbedoNuisance::AlbedoNuisance(const ScanGeometry& geometry, int measurements, int degree) {
  // Wall coordinates, scaled to [-1, 1] over the scan.
  std::vector<Eigen::Vector2d> wall(measurements);
  for (int m = 0; m < measurements; ++m) {
    const MeasurementPair p = geometry.pair(m);
    const Eigen::Vector3d q = 0.5 * (geometry.laser_points[p.laser] + geometry.sensor_points[p.sensor]);
    wall[m] = q.head<2>();
  }
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
  for (const Eigen::Vector2d& w : wall) lo = lo.cwiseMin(w), hi = hi.cwiseMax(w);
  const Eigen::Vector2d centre = 0.5 * (lo + hi), half = (0.5 * (hi - lo)).cwiseMax(1e-12);
  phi_.assign(measurements, {});
  // Terms u^i v^j with 1 <= i + j <= degree (an axis with no extent has none).
  for (int d = 1; d <= degree; ++d)
    for (int j = 0; j <= d; ++j) {
      const int i = d - j;
      if ((i > 0 && hi.x() - lo.x() < 1e-9) || (j > 0 && hi.y() - lo.y() < 1e-9)) continue;
      const auto power = [](const char* axis, int k) {
        return k == 0 ? std::string() : k == 1 ? std::string(axis) : fmt::format("{}^{}", axis, k);
      };
      names_.push_back(power("u", i) + (i > 0 && j > 0 ? "*" : "") + power("v", j));
      for (int m = 0; m < measurements; ++m) {
        const Eigen::Vector2d uv = (wall[m] - centre).cwiseQuotient(half);
        phi_[m].push_back(std::pow(uv.x(), i) * std::pow(uv.y(), j));
      }
    }
}

double AlbedoNuisance::LogGain(std::span<const double> coefficients, int m) const {
  double log_gain = 0.0;
  for (int j = 0; j < terms(); ++j) log_gain += coefficients[j] * phi_[m][j];
  return log_gain;
}

void AlbedoNuisance::ApplyTo(std::span<const double> coefficients, SensorModel* model) const {
  if (terms() == 0) return;
  const int measurements = static_cast<int>(phi_.size());
  if (model->gain.empty()) model->gain.assign(measurements, 1.0);
  for (int m = 0; m < measurements; ++m) model->gain[m] *= std::exp(LogGain(coefficients, m));
}

std::vector<double> AlbedoNuisance::ScanOrderBeyondAlbedo(std::span<const double> scan_position) const {
  const int measurements = static_cast<int>(phi_.size());
  Eigen::MatrixXd a(measurements, terms() + 1);
  Eigen::VectorXd s(measurements);
  for (int m = 0; m < measurements; ++m) {
    a(m, 0) = 1.0;
    for (int j = 0; j < terms(); ++j) a(m, j + 1) = phi_[m][j];
    s[m] = scan_position[m];
  }
  const Eigen::VectorXd fit = a.colPivHouseholderQr().solve(s);
  const Eigen::VectorXd rest = s - a * fit;
  return {rest.data(), rest.data() + measurements};
}

}  // namespace umbra::recon::diagnose
