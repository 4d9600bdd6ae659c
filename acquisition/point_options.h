// How a stream of records is split into scan points: one point for the whole stream, a new point at each
// marker record (the galvo's "next point" trigger), on a fixed time schedule (dwell time per point), or
// after a fixed number of photons.
#pragma once

#include <cstdint>

#include "core/status.h"

namespace umbra::acquisition {

enum class PointDelimiter {
  kNone,         // the whole stream is point 0
  kMarker,       // each marker record with a bit of `marker_mask` starts the next point; events before
                 // the first such marker belong to no point
  kSchedule,     // point k covers true times [start_s + k dwell_s, start_s + (k+1) dwell_s)
  kPhotonCount,  // point k holds photons k*photons_per_point .. (k+1)*photons_per_point - 1
};

const char* PointDelimiterName(PointDelimiter d);

struct PointOptions {
  PointDelimiter delimiter = PointDelimiter::kNone;
  std::uint16_t marker_mask = 0x1;
  double dwell_s = 0.0;
  double start_s = 0.0;
  std::uint64_t photons_per_point = 0;
  // Stop after this many points (0: as many as the stream holds, up to the storage limit).
  std::int64_t max_points = 0;
  // Histogram storage limit: a corrupt stream or a tiny dwell time must not allocate without bound.
  std::uint64_t max_storage_bytes = 4ull << 30;

  Status Validate() const;
};

}  // namespace umbra::acquisition
