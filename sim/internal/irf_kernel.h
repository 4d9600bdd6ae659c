// The IRF discretised on a histogram's bins as an integer-shift kernel: a count in bin b moves to bins
// b + first_shift + k with weights weights[k] (sum 1). Apply is the convolution, ApplyAdjoint its transpose
// (for gradients). Irf::Discretise defines the bins: entry k covers delays [start + k w, start + (k+1) w).
#pragma once

#include <algorithm>
#include <span>
#include <vector>

#include "core/sensor_model.h"

namespace umbra::sim {

struct IrfKernel {
  std::vector<double> weights;
  int first_shift = 0;

  static IrfKernel Make(const Irf& irf, double bin_width_ps);
  bool identity() const { return weights.size() == 1 && first_shift == 0; }

  template <typename T>
  void Apply(std::span<const T> in, std::span<T> out) const {
    const int n = static_cast<int>(in.size());
    for (T& v : out) v = T(0);
    const int nk = static_cast<int>(weights.size());
    for (int b = 0; b < n; ++b) {
      const T x = in[b];
      if (x == T(0)) continue;
      const int lo = std::max(0, -(b + first_shift)), hi = std::min(nk, n - (b + first_shift));
      for (int k = lo; k < hi; ++k) out[b + first_shift + k] += static_cast<T>(x * weights[k]);
    }
  }
  template <typename T>
  void ApplyAdjoint(std::span<const T> in, std::span<T> out) const {
    const int n = static_cast<int>(in.size());
    const int nk = static_cast<int>(weights.size());
    for (int b = 0; b < n; ++b) {
      double acc = 0.0;
      const int lo = std::max(0, -(b + first_shift)), hi = std::min(nk, n - (b + first_shift));
      for (int k = lo; k < hi; ++k) acc += weights[k] * in[b + first_shift + k];
      out[b] = static_cast<T>(acc);
    }
  }
};

}  // namespace umbra::sim
