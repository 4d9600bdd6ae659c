// f-k (Stolt) migration (Lindell, Wetzstein, O'Toole, ACM TOG 38(4), 2019): the confocal measurement is a
// wavefield recorded at z = 0 from an "exploding reflector" moving at c/2. In the Fourier domain migration
// is a change of variables: the volume at (kx, ky, kz) takes the data spectrum at
//   f = sqrt(kx^2 + ky^2 + kz^2)  (depth frequencies, cycles per metre)
// scaled by the Jacobian kz / f, kz > 0. Steps: amplitude sqrt(t^2 H), 2x zero padding, FFT, Stolt
// interpolation (linear along kz), inverse FFT, |.|^2. Non-confocal captures on a planar or nearly planar
// wall go through the midpoint approximation (ToConfocalCube, with its first-order height correction).
#pragma once

#include <memory>

#include "recon/method.h"

namespace umbra::recon {

class FkMethod : public ReconstructionMethod {
 public:
  FkMethod();
  ~FkMethod() override;
  std::string name() const override { return "fk"; }
  Result<Volume> Reconstruct(const Capture& capture, const ReconOptions& options,
                             ReconSummary* summary) override;

 private:
  struct Cache;
  std::unique_ptr<Cache> cache_;
};

}  // namespace umbra::recon
