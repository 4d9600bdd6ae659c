#include "acquisition/point_options.h"

#include <fmt/format.h>
#include <cmath>

namespace umbra::acquisition {

const char* PointDelimiterName(PointDelimiter d) {
  switch (d) {
    case PointDelimiter::kNone:
      return "none";
    case PointDelimiter::kMarker:
      return "marker";
    case PointDelimiter::kSchedule:
      return "schedule";
    case PointDelimiter::kPhotonCount:
      return "photon_count";
  }
  return "none";
}

Status PointOptions::Validate() const {
  if (delimiter == PointDelimiter::kMarker && marker_mask == 0) {
    return InvalidArgumentError("points: marker_mask must name at least one marker bit");
  }
  if (delimiter == PointDelimiter::kSchedule && !(dwell_s > 0 && std::isfinite(dwell_s))) {
    return InvalidArgumentError(fmt::format("points: dwell_s must be positive, got {}", dwell_s));
  }
  if (delimiter == PointDelimiter::kSchedule && !(start_s >= 0 && std::isfinite(start_s))) {
    return InvalidArgumentError(fmt::format("points: start_s must be >= 0, got {}", start_s));
  }
  if (delimiter == PointDelimiter::kPhotonCount && photons_per_point == 0) {
    return InvalidArgumentError("points: photons_per_point must be positive");
  }
  if (max_points < 0) return InvalidArgumentError("points: max_points must be >= 0");
  if (max_storage_bytes == 0) return InvalidArgumentError("points: max_storage_bytes must be positive");
  return Status::Ok();
}

}  // namespace umbra::acquisition
