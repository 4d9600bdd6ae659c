#include "core/time_axis.h"

#include <fmt/format.h>

namespace umbra {

Status TimeAxis::Validate() const {
  if (bins <= 0) return InvalidArgumentError(fmt::format("time axis: bins must be positive, got {}", bins));
  if (!(bin_width_s > 0.0) || !std::isfinite(bin_width_s))
    return InvalidArgumentError(fmt::format("time axis: bin width must be positive, got {} s", bin_width_s));
  if (!std::isfinite(start_s)) return InvalidArgumentError("time axis: start time is not finite");
  return Status::Ok();
}

}  // namespace umbra
