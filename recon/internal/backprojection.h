// Ellipsoidal backprojection (Velten et al., Nat. Commun. 3, 745, 2012) for arbitrary (laser, sensor)
// pairs and non-planar walls: every voxel x sums, over all measurements, the histogram value at the optical
// path |x - l| + |x - s| (linear interpolation between bins). `fbp` then applies a Laplacian-of-Gaussian
// along z (the derivative filter that turns the blurred backprojection into sharp surfaces) and keeps the
// positive part. Confocal scans of a planar wall take the same (spherical) backprojection as a light-cone
// convolution (recon/lct.h, adjoint filter) on the scan grid, then resampled to the requested depth planes;
// every other geometry is summed directly.
#pragma once

#include <memory>

#include "core/progress_callback.h"
#include "core/volume.h"
#include "recon/internal/lct.h"
#include "recon/method.h"
#include "recon/preprocess.h"

namespace umbra::recon {

// The unfiltered backprojection of prepared histograms into a volume over `bounds`, its voxel columns
// reported through `progress`.
Volume Backproject(const PreparedCapture& prepared, const Bounds& bounds, int nx, int ny, int nz, int threads,
                   const ProgressCallback& progress = {});

// The volume resampled along z onto `z` (linear interpolation where finer, maximum over each new cell where
// coarser than the input).
Volume ResampleZ(const Volume& in, const std::vector<double>& z);

// -d^2/dz^2 of a Gaussian-smoothed (sigma in voxels; 0: none) copy of each z column, clamped at zero.
void FilterLaplacianZ(Volume* volume, double sigma_voxels, int threads);

class BackprojectionMethod : public ReconstructionMethod {
 public:
  explicit BackprojectionMethod(bool filtered)
      : filtered_(filtered), cone_(std::make_unique<LctMethod>(LctMethod::Filter::kAdjoint)) {}
  std::string name() const override { return filtered_ ? "fbp" : "bp"; }
  Result<Volume> Reconstruct(const Capture& capture, const ReconOptions& options,
                             ReconSummary* summary) override;

 private:
  bool filtered_;
  std::unique_ptr<LctMethod> cone_;  // keeps its FFT plans between calls
};

}  // namespace umbra::recon
