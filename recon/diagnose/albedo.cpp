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
  phi_.resize(measurements);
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
  coefficients_.assign(names_.size(), 0.0);
}

void AlbedoNuisance::Update(const ForwardData& data, std::span<const double> predicted,
                            std::span<const double> background) {
  const int terms = this->terms();
  if (terms == 0) return;
  const int n = data.time.bins;
  // The current model's counts are lambda_b = g S_b + B_b per measurement (S: signal, B: background);
  // the gain becomes g exp(c0 + sum_j dc_j phi_j): per measurement the score A_m = sum_b S_b (k_b / lambda_b
  // - 1) and Fisher information F_m = sum_b S_b^2 / lambda_b, both per unit of log gain after multiplying
  // by the factor's effect. Fisher scoring on (c0, dc), a few steps, each re-evaluating lambda exactly.
  Eigen::VectorXd dc = Eigen::VectorXd::Zero(terms + 1);
  for (int step = 0; step < 8; ++step) {
    Eigen::VectorXd score = Eigen::VectorXd::Zero(terms + 1);
    Eigen::MatrixXd fisher = Eigen::MatrixXd::Zero(terms + 1, terms + 1);
    for (int m = 0; m < data.measurements; ++m) {
      Eigen::VectorXd phi(terms + 1);
      phi[0] = 1.0;
      for (int j = 0; j < terms; ++j) phi[j + 1] = phi_[m][j];
      const double f = std::exp(phi.dot(dc));
      double a = 0.0, info = 0.0;
      for (int b = 0; b < n; ++b) {
        const size_t i = static_cast<size_t>(m) * n + b;
        const double s = std::max(predicted[i] - background[i], 0.0) * f;
        const double lambda = std::max(s + background[i], 1e-300);
        a += s * (data.counts[i] / lambda - 1.0);
        info += s * s / lambda;
      }
      score += a * phi;
      fisher += info * phi * phi.transpose();
    }
    Eigen::VectorXd delta = fisher.ldlt().solve(score);
    if (!delta.allFinite()) break;
    const double largest = delta.cwiseAbs().maxCoeff();
    if (largest > 0.5) delta *= 0.5 / largest;  // steps of at most a factor e^0.5 per point
    dc += delta;
    if (largest < 1e-8) break;
  }
  // The constant goes to the global scale (refitted by the caller).
  for (int j = 0; j < terms; ++j) coefficients_[j] += dc[j + 1];
}

void AlbedoNuisance::ApplyTo(std::span<const double> capture_gain, SensorModel* model) const {
  if (terms() == 0) return;
  const int measurements = static_cast<int>(phi_.size());
  model->gain.assign(measurements, 1.0);
  for (int m = 0; m < measurements; ++m) {
    double log_gain = 0.0;
    for (int j = 0; j < terms(); ++j) log_gain += coefficients_[j] * phi_[m][j];
    model->gain[m] = (capture_gain.empty() ? 1.0 : capture_gain[m]) * std::exp(log_gain);
  }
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
