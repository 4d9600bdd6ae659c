// Phasor-field virtual waves (Liu et al., Nature 572, 620, 2019; Liu, Bauer, Velten, Nat. Commun. 11, 2020):
// the transients are filtered with a virtual illumination pulse P(t) = exp(i 2 pi c t / lambda) times a
// Gaussian window (+-3 sigma spans `cycles` wavelengths), and the resulting phasor field on the wall is
// propagated into the hidden volume with the Rayleigh-Sommerfeld diffraction (RSD) integral
//   U(x) = sum_s P_s(d(x, s)) ,  per frequency  sum_s P_s(w) exp(i w d / c) / r,
// and the image is |U| (the focused virtual wave evaluated at the time it left the hidden point).
//  - Confocal scans on a regular planar grid: the fast RSD of Liu 2020 - per frequency of the band and per
//    depth plane a 2-D FFT convolution with the sampled kernel exp(i 2 pi f 2r) / r on a 2x padded grid
//    (path 2r for the round trip), summed over frequencies in the spectral domain.
//  - Any other geometry (non-confocal, non-planar walls): the same phasor field backpropagated by direct
//    summation over (laser, sensor) pairs with path |x - l| + |x - s| (the time-domain RSD).
#pragma once

#include <complex>
#include <vector>

#include "recon/method.h"
#include "recon/preprocess.h"

namespace umbra::recon {

struct PhasorPulse {
  double wavelength_m = 0;  // of optical path
  double sigma_m = 0;       // Gaussian window, metres of optical path
  // The spectral weight of the pulse at frequency f (cycles per metre of path), peak 1.
  double Weight(double f) const;
};

// Complex phasor field of one histogram (bins of width dp): its convolution with the virtual pulse,
// computed in the Fourier domain (positive frequencies only: an analytic signal).
std::vector<std::complex<float>> PhasorFilter(const float* histogram, int bins, double bin_width_m,
                                              const PhasorPulse& pulse);

class PhasorMethod : public ReconstructionMethod {
 public:
  std::string name() const override { return "phasor"; }
  Result<Volume> Reconstruct(const Capture& capture, const ReconOptions& options,
                             ReconSummary* summary) override;
};

}  // namespace umbra::recon
