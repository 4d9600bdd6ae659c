#include "recon/synthesis/blob_field.h"

#include <algorithm>
#include <cmath>

namespace umbra::recon::synthesis {

BlobField::BlobField(std::vector<Blob> blobs, double sigma0, double level)
    : blobs_(std::move(blobs)), sigma0_(sigma0), level_(level) {
  u_.resize(blobs_.size());
  for (size_t i = 0; i < blobs_.size(); ++i) {
    const double r = std::clamp(blobs_[i].sigma / sigma0_, 1e-6, 1.0 - 1e-9);
    blobs_[i].sigma = r * sigma0_;
    u_[i] = std::log(r / (1.0 - r));
  }
  BuildGrid();
}

BlobField BlobField::FromParameters(const double* theta, int num_blobs, double sigma0, double level,
                                    const double* log_albedo) {
  BlobField f;
  f.sigma0_ = sigma0;
  f.level_ = level;
  f.blobs_.resize(num_blobs);
  f.u_.resize(num_blobs);
  for (int i = 0; i < num_blobs; ++i) {
    const double* t = theta + kParamsPerBlob * i;
    Blob& b = f.blobs_[i];
    b.centre = Eigen::Vector3d(t[0], t[1], t[2]);
    f.u_[i] = t[3];
    b.sigma = sigma0 / (1.0 + std::exp(-t[3]));
    b.weight = std::exp(t[4]);
    b.albedo = log_albedo ? std::exp(log_albedo[i]) : 1.0;
  }
  f.BuildGrid();
  return f;
}

std::vector<double> BlobField::Parameters() const {
  std::vector<double> theta(blobs_.size() * kParamsPerBlob);
  for (size_t i = 0; i < blobs_.size(); ++i) {
    double* t = theta.data() + kParamsPerBlob * i;
    t[0] = blobs_[i].centre.x();
    t[1] = blobs_[i].centre.y();
    t[2] = blobs_[i].centre.z();
    t[3] = u_[i];
    t[4] = std::log(blobs_[i].weight);
  }
  return theta;
}

std::vector<double> BlobField::LogAlbedos() const {
  std::vector<double> beta(blobs_.size());
  for (size_t i = 0; i < blobs_.size(); ++i) beta[i] = std::log(blobs_[i].albedo);
  return beta;
}

void BlobField::BuildGrid() {
  cell_ = kCutoffSigmas * sigma0_;
  if (blobs_.empty() || !(cell_ > 0)) {
    dims_.setZero();
    cell_start_.assign(1, 0);
    cell_blobs_.clear();
    return;
  }
  Eigen::Vector3d lo = blobs_[0].centre, hi = lo;
  for (const Blob& b : blobs_) lo = lo.cwiseMin(b.centre), hi = hi.cwiseMax(b.centre);
  origin_ = lo;
  for (int a = 0; a < 3; ++a) dims_[a] = static_cast<int>(std::floor((hi[a] - lo[a]) / cell_)) + 1;
  const size_t cells = static_cast<size_t>(dims_[0]) * dims_[1] * dims_[2];
  auto cell_of = [&](const Eigen::Vector3d& c) {
    Eigen::Vector3i k;
    for (int a = 0; a < 3; ++a)
      k[a] = std::clamp(static_cast<int>(std::floor((c[a] - origin_[a]) / cell_)), 0, dims_[a] - 1);
    return (static_cast<size_t>(k[0]) * dims_[1] + k[1]) * dims_[2] + k[2];
  };
  cell_start_.assign(cells + 1, 0);
  for (const Blob& b : blobs_) ++cell_start_[cell_of(b.centre) + 1];
  for (size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_blobs_.resize(blobs_.size());
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (int i = 0; i < num_blobs(); ++i) cell_blobs_[fill[cell_of(blobs_[i].centre)]++] = i;
}

template <typename Fn>
void BlobField::ForNearby(const Eigen::Vector3d& x, Fn&& fn) const {
  if (blobs_.empty()) return;
  Eigen::Vector3i k;
  for (int a = 0; a < 3; ++a) k[a] = static_cast<int>(std::floor((x[a] - origin_[a]) / cell_));
  for (int i = k[0] - 1; i <= k[0] + 1; ++i) {
    if (i < 0 || i >= dims_[0]) continue;
    for (int j = k[1] - 1; j <= k[1] + 1; ++j) {
      if (j < 0 || j >= dims_[1]) continue;
      for (int l = k[2] - 1; l <= k[2] + 1; ++l) {
        if (l < 0 || l >= dims_[2]) continue;
        const size_t c = (static_cast<size_t>(i) * dims_[1] + j) * dims_[2] + l;
        for (int n = cell_start_[c]; n < cell_start_[c + 1]; ++n) {
          const int b = cell_blobs_[n];
          const Blob& blob = blobs_[b];
          const Eigen::Vector3d d = x - blob.centre;
          const double r2 = d.squaredNorm();
          const double s2 = blob.sigma * blob.sigma;
          if (r2 > kCutoffSigmas * kCutoffSigmas * s2) continue;
          fn(b, d, r2, s2, blob.weight * std::exp(-0.5 * r2 / s2));
        }
      }
    }
  }
}

double BlobField::Value(const Eigen::Vector3d& x) const {
  double f = 0;
  ForNearby(x, [&](int, const Eigen::Vector3d&, double, double, double wg) { f += wg; });
  return f;
}

double BlobField::ValueAndGradient(const Eigen::Vector3d& x, Eigen::Vector3d* gradient) const {
  double f = 0;
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  ForNearby(x, [&](int, const Eigen::Vector3d& d, double, double s2, double wg) {
    f += wg;
    g -= (wg / s2) * d;
  });
  *gradient = g;
  return f;
}

void BlobField::AddTermDerivative(int b, const Eigen::Vector3d& d, double r2, double s2, double wg,
                                  double scale, double* grad) const {
  double* g = grad + kParamsPerBlob * b;
  const double sigma = blobs_[b].sigma;
  // dk/dc = wg (x - c) / sigma^2; dk/dsigma = wg r^2 / sigma^3, dsigma/du = sigma (1 - sigma / sigma0);
  // dk/dv = w g (w = exp(v)).
  const double a = scale * wg / s2;
  g[0] += a * d.x();
  g[1] += a * d.y();
  g[2] += a * d.z();
  g[3] += a * r2 * (1.0 - sigma / sigma0_);
  g[4] += scale * wg;
}

void BlobField::AccumulateParameterGradient(const Eigen::Vector3d& x, double scale, double* grad) const {
  ForNearby(x, [&](int b, const Eigen::Vector3d& d, double r2, double s2, double wg) {
    AddTermDerivative(b, d, r2, s2, wg, scale, grad);
  });
}

double BlobField::Albedo(const Eigen::Vector3d& x, Eigen::Vector3d* gradient) const {
  double k = 0, ak = 0;
  Eigen::Vector3d dk = Eigen::Vector3d::Zero(), dak = Eigen::Vector3d::Zero();
  ForNearby(x, [&](int b, const Eigen::Vector3d& d, double, double s2, double wg) {
    k += wg, ak += blobs_[b].albedo * wg;
    dk -= (wg / s2) * d, dak -= (blobs_[b].albedo * wg / s2) * d;
  });
  if (!(k > 0)) {
    if (gradient) gradient->setZero();
    return 1.0;
  }
  const double a = ak / k;
  if (gradient) *gradient = (dak - a * dk) / k;
  return a;
}

void BlobField::AccumulateAlbedoGradient(const Eigen::Vector3d& x, double scale, double* grad,
                                         double* grad_log_albedo) const {
  double k = 0, ak = 0;
  ForNearby(x, [&](int b, const Eigen::Vector3d&, double, double, double wg) {
    k += wg, ak += blobs_[b].albedo * wg;
  });
  if (!(k > 0)) return;
  const double a = ak / k;
  ForNearby(x, [&](int b, const Eigen::Vector3d& d, double r2, double s2, double wg) {
    AddTermDerivative(b, d, r2, s2, wg, scale * (blobs_[b].albedo - a) / k, grad);
    grad_log_albedo[b] += scale * blobs_[b].albedo * wg / k;
  });
}

Bounds BlobField::SupportBounds() const {
  Bounds b;
  if (blobs_.empty()) return b;
  Eigen::Vector3d lo = blobs_[0].centre, hi = lo;
  for (const Blob& blob : blobs_) {
    const Eigen::Vector3d r = Eigen::Vector3d::Constant(4.0 * blob.sigma);
    lo = lo.cwiseMin(blob.centre - r);
    hi = hi.cwiseMax(blob.centre + r);
  }
  return Bounds{lo.x(), hi.x(), lo.y(), hi.y(), lo.z(), hi.z()};
}

}  // namespace umbra::recon::synthesis
