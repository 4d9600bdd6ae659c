#include "sim/internal/irf_kernel.h"

#include <cmath>

namespace umbra::sim {

IrfKernel IrfKernel::Make(const Irf& irf, double bin_width_ps) {
  IrfKernel kernel;
  double start_ps = 0.0;
  kernel.weights = irf.Discretise(bin_width_ps, &start_ps);
  // Entry k's delay interval [start + k w, start + (k+1) w) maps to the shift of its left edge rounded to the
  // nearest bin centre convention Discretise uses (analytic models: centred bins, start = (j - 1/2) w).
  kernel.first_shift = static_cast<int>(std::floor(start_ps / bin_width_ps + 0.5 + 1e-6));
  // Trim negligible tails to keep the convolution short.
  size_t lo = 0, hi = kernel.weights.size();
  while (hi > lo + 1 && kernel.weights[hi - 1] < 1e-12) --hi;
  while (lo + 1 < hi && kernel.weights[lo] < 1e-12) ++lo;
  kernel.weights = std::vector<double>(kernel.weights.begin() + lo, kernel.weights.begin() + hi);
  kernel.first_shift += static_cast<int>(lo);
  return kernel;
}

}  // namespace umbra::sim
