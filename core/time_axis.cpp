#include "core/time_axis.h"

#include <fmt/format.h>

namespace umbra {

Status TimeAxis::Validate() const {
  if (bins <= 0) return InvalidArgumentError(fmt::format("time axis: bins must be positive, got {}", bins));
  if (bins > kMaxBins)
    return InvalidArgumentError(fmt::format("time axis: {} bins, more than the limit of {}", bins, kMaxBins));
  if (!(bin_width_s > 0.0 && bin_width_s <= kMaxBinWidthS))
    return InvalidArgumentError(fmt::format(
        "time axis: bin width must be positive and at most {} s, got {:.6g} s", kMaxBinWidthS, bin_width_s));
  if (!(std::abs(start_s) <= kMaxTimeS) || !(bins * bin_width_s <= kMaxTimeS))
    return InvalidArgumentError(
        fmt::format("time axis: start {:.6g} s and span {:.6g} s must lie within +-{} s", start_s,
                    bins * bin_width_s, kMaxTimeS));
  return Status::Ok();
}

}  // namespace umbra
