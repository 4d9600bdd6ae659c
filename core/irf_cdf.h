// The cumulative distribution of the analytic IRF models (Gaussian; EMG, the Gaussian convolved with an
// exponential tail), templated on the scalar: Irf::Discretise integrates the response over bins with it,
// and fits (calibration, with ceres::Jet) integrate the same response over their bins.
#pragma once

#include <cmath>

namespace umbra {

// P(detected time <= t) for a response centred at `offset` (ps throughout). tau > 0 gives the EMG
// (Grushka 1972): Phi(x/s) - exp(-x/tau + s^2/(2 tau^2)) Phi(x/s - s/tau), the second term in log space.
template <typename T>
T IrfCdf(const T& t, const T& sigma, const T& tau, const T& offset, bool emg) {
  using std::erfc;
  using std::exp;
  using std::log;
  constexpr double kSqrt2 = 1.4142135623730951, kSqrtPi = 1.7724538509055159;
  const T x = t - offset;
  const T gauss_cdf = 0.5 * erfc(-x / (sigma * kSqrt2));
  if (!emg) return gauss_cdf;
  const T z = (sigma / tau - x / sigma) / kSqrt2;  // Phi(u) = erfc(z) / 2, u = x/s - s/tau
  // Far in erfc's tail (where it underflows in double) its asymptote exp(-z^2) / (z sqrt(pi)) (1 - 1/(2z^2)).
  const T log_phi =
      z > T(25.0) ? log(0.5 / kSqrtPi) - z * z - log(z) + log(1.0 - 0.5 / (z * z)) : log(0.5 * erfc(z));
  return gauss_cdf - exp(-x / tau + sigma * sigma / (2.0 * tau * tau) + log_phi);
}

// The sum of two EMGs of one Gaussian (IrfModel::kEmg2): weight 1 - w with tail tau, w with tail tau2. A
// tail of 0 is none (the Gaussian, as for kEmg): the EMG's exponent and erfc terms overflow as tau -> 0.
template <typename T>
T IrfCdf2(const T& t, const T& sigma, const T& tau, const T& tau2, const T& w, const T& offset) {
  return (1.0 - w) * IrfCdf(t, sigma, tau, offset, tau > T(0.0)) +
         w * IrfCdf(t, sigma, tau2, offset, tau2 > T(0.0));
}

}  // namespace umbra
