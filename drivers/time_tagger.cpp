#include "drivers/time_tagger.h"

#include <fmt/format.h>

namespace umbra::drivers {

const char* TaggerModeName(TaggerMode mode) { return mode == TaggerMode::kT2 ? "T2" : "T3"; }

Status TaggerConfig::Validate() const {
  // PicoQuant's largest divider is 16 (HydraHarp) to 64; beyond 1024 the sync is all but gone.
  if (sync_divider < 1 || sync_divider > 1024 || (sync_divider & (sync_divider - 1)) != 0)
    return InvalidArgumentError(
        fmt::format("tagger config: sync_divider {} must be a power of two in 1..1024", sync_divider));
  if (binning < 0 || binning > 24)
    return InvalidArgumentError(fmt::format("tagger config: binning {} is outside [0, 24]", binning));
  return Status::Ok();
}

}  // namespace umbra::drivers
