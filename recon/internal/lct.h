// The light-cone transform (O'Toole, Lindell, Wetzstein, Nature 555, 338, 2018) for confocal scans of a
// planar wall: after the change of variables v = (ct/2)^2 the confocal forward model is a 3-D convolution
// with the light cone v = u + (x^2 + y^2), inverted with a Wiener filter in the Fourier domain.
//   1. radiometry: multiply each transient by t^4 (diffuse) or t^2 (retroreflective), t normalised to [0, 1];
//   2. resample t -> v = t^2 with the paper's operator (M^2 fine samples of v, each taking the t-sample
//      ceil(sqrt(x)) with weight 1/sqrt(x), then box-averaged down to M), padded 2x in x, y and v;
//   3. V = IFFT( FFT(tau) conj(K) / (|K|^2 + 1/snr) ), K the FFT of the unit-L2-norm cone;
//   4. resample back with the transpose, keep the positive part.
// Non-confocal captures on a planar or nearly planar wall go through the midpoint approximation
// (ToConfocalCube, with its first-order correction of the wall points' heights).
#pragma once

#include <memory>
#include <vector>

#include "recon/internal/fft.h"
#include "recon/method.h"
#include "recon/preprocess.h"

namespace umbra::recon {

// The M x M resampling operator t -> v of the paper, as sparse rows: row i (v-bin i) has entries
// (col[k], weight[k]) for k in [row_start[i], row_start[i + 1]). Its transpose maps back.
struct SparseRows {
  std::vector<int> row_start, col;
  std::vector<float> weight;
  int rows() const { return static_cast<int>(row_start.size()) - 1; }
};
SparseRows LctResamplingOperator(int m);

// The plan of LctSnrFromCapture's transform, kept between calls of equal size.
struct SnrPlan {
  int len = 0, n = 0;
  std::unique_ptr<FftPlan> plan;
};

class LctMethod : public ReconstructionMethod {
 public:
  // kAdjoint: conj(K) instead of the Wiener inverse and no radiometric weighting, i.e. the confocal
  // (spherical) backprojection computed as a light-cone convolution (the `isbackproj` of the paper's code);
  // bp and fbp use it for confocal planar scans.
  enum class Filter { kWiener, kAdjoint };
  explicit LctMethod(Filter filter = Filter::kWiener);
  ~LctMethod() override;
  std::string name() const override { return "lct"; }
  Result<Volume> Reconstruct(const Capture& capture, const ReconOptions& options,
                             ReconSummary* summary) override;
  // The transform of a prepared cube (bins a power of two), cropped to options.volume when set; adds its
  // stage timings and parameters to `summary`.
  Result<Volume> ReconstructCube(const ConfocalCube& cube, const ReconOptions& options, int threads,
                                 ReconSummary* summary);

 private:
  struct Cache;
  Filter filter_;
  std::unique_ptr<Cache> cache_;
  SnrPlan snr_plan_;  // LctSnrFromCapture's
};

// Wiener SNR measured on the capture: the 1/snr of step 3 is the noise-to-signal power ratio of the
// unknown volume, with a unit-norm kernel that of the data. Per temporal frequency of the histograms over
// the signal's bins (TimeProfile), mean power over the measurements; the noise is white and measured in the
// upper half of the band, where the IRF leaves no signal (Poisson noise grows with the signal, so the
// background's noise would underestimate it); snr = sum of the power above that noise / the noise's sum
// (DC excluded). 0.8 (the paper's) when no signal was found, clamped to [0.01, 100] (100: no noise).
// `plan_cache`: reused when of the right size (else replaced).
double LctSnrFromCapture(const PreparedCapture& prep, SnrPlan* plan_cache = nullptr);

// The voxel grid of a confocal cube (x = x0 + i dx, y, z = (k + 0.5) dz), cropped to `bounds` when given.
Volume CubeVolume(const ConfocalCube& cube, const std::optional<Bounds>& bounds, int* ix0, int* iy0,
                  int* iz0);

}  // namespace umbra::recon
