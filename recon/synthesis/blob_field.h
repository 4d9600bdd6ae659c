// The scene model G(P) of analysis-by-synthesis (Iseringhausen & Hullin, "Non-line-of-sight reconstruction
// using efficient transient rendering", ACM TOG 2020): the hidden surface is the level set {f = level} of a
// sum of isotropic Gaussian blobs
//   f(x) = sum_i w_i exp(-|x - c_i|^2 / (2 sigma_i^2)).
// The optimiser sees unconstrained parameters per blob, theta_i = (c_x, c_y, c_z, u, v) with
//   sigma_i = sigma0 * logistic(u)  (so 0 < sigma_i < sigma0, the size bound of the paper),
//   w_i = exp(v)                     (positive weights),
// and the field's derivatives with respect to them (for the level-set vertex derivatives).
// Optionally every blob carries an albedo a_i = exp(beta_i) (beta a sixth parameter, kept in a block after
// the 5 N shape parameters); the surface's albedo at x is the blobs' mean weighted by their share of f,
//   A(x) = sum_i a_i k_i(x) / sum_i k_i(x),  k_i = w_i exp(-|x - c_i|^2 / (2 sigma_i^2)).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/volume.h"

namespace umbra::recon::synthesis {

struct Blob {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double sigma = 0.0;
  double weight = 0.0;
  double albedo = 1.0;  // relative (the objective's global scale absorbs the absolute level)
};

constexpr int kParamsPerBlob = 5;  // c_x, c_y, c_z, u, v

class BlobField {
 public:
  BlobField() = default;
  BlobField(std::vector<Blob> blobs, double sigma0, double level = 1.0);

  // From/to the optimiser's unconstrained parameters (kParamsPerBlob per blob).
  // `log_albedo` (num_blobs values beta_i) may be null: every albedo 1.
  static BlobField FromParameters(const double* theta, int num_blobs, double sigma0, double level = 1.0,
                                  const double* log_albedo = nullptr);
  std::vector<double> Parameters() const;
  std::vector<double> LogAlbedos() const;

  const std::vector<Blob>& blobs() const { return blobs_; }
  int num_blobs() const { return static_cast<int>(blobs_.size()); }
  double sigma0() const { return sigma0_; }
  double level() const { return level_; }

  // f(x) and its spatial gradient.
  double Value(const Eigen::Vector3d& x) const;
  double ValueAndGradient(const Eigen::Vector3d& x, Eigen::Vector3d* gradient) const;

  // Adds scale * df(x)/dtheta to grad (kParamsPerBlob per blob, the unconstrained parameters).
  void AccumulateParameterGradient(const Eigen::Vector3d& x, double scale, double* grad) const;

  // A(x) and its spatial gradient (1 and 0 where no blob reaches x).
  double Albedo(const Eigen::Vector3d& x, Eigen::Vector3d* gradient) const;
  // Adds scale * dA(x)/dtheta to grad (kParamsPerBlob per blob) and scale * dA(x)/dbeta_i to
  // grad_log_albedo (one per blob): dA/dtheta_i = (a_i - A) / K dk_i/dtheta_i, dA/dbeta_i = a_i k_i / K.
  void AccumulateAlbedoGradient(const Eigen::Vector3d& x, double scale, double* grad,
                                double* grad_log_albedo) const;

  // Box holding every point where some blob exceeds `fraction` of the level (blobs too weak to reach it
  // alone still count within 3 sigma).
  Bounds SupportBounds() const;

  // Blobs within the cut-off radius of x (kCutoffSigmas sigma; exp(-12.5) = 3.7e-6 beyond) — via a
  // uniform hash grid built at construction.
  static constexpr double kCutoffSigmas = 5.0;

 private:
  template <typename Fn>
  void ForNearby(const Eigen::Vector3d& x, Fn&& fn) const;
  // Adds scale * dk_b/dtheta_b (k_b = wg, the blob's term at offset d = x - c_b) to g.
  void AddTermDerivative(int b, const Eigen::Vector3d& d, double r2, double s2, double wg, double scale,
                         double* g) const;
  void BuildGrid();

  std::vector<Blob> blobs_;
  std::vector<double> u_;  // logistic pre-images of sigma / sigma0 (kept for dsigma/du)
  double sigma0_ = 0.0;
  double level_ = 1.0;
  // Uniform grid of cells of size cell_ over the blobs' cut-off boxes: cell -> blob indices.
  double cell_ = 1.0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<int> cell_start_, cell_blobs_;
};

}  // namespace umbra::recon::synthesis
