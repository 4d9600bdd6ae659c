// The Poisson deviance residual of one bin, for maximum-likelihood fits of counts with Ceres: least squares
// on sign(m - c) sqrt(2 (m - c + c log(c / m))) is the Poisson likelihood fit (unbiased at low counts,
// unlike chi^2 weighted by the data). Templated on the scalar (ceres::Jet).
#pragma once

#include <algorithm>
#include <cmath>

namespace umbra::calibration {

template <typename T>
T PoissonDevianceResidual(const T& expected, double count) {
  using std::log;
  using std::sqrt;
  const T m = expected + 1e-12;
  const T diff = m - count;
  const T deviance = count > 0 ? T(2.0) * (diff + count * log(count / m)) : T(2.0) * m;
  // Near m = c the deviance is ~(m - c)^2 / c; that form where the square root is ill-conditioned.
  if (deviance < T(1e-10)) return diff / sqrt(std::max(count, 1.0));
  return diff < T(0.0) ? -sqrt(deviance) : sqrt(deviance);
}

}  // namespace umbra::calibration
