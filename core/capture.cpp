#include "core/capture.h"

#include <fmt/format.h>

namespace umbra {

Capture Capture::Zeros(ScanGeometry geometry, TimeAxis time) {
  Capture c;
  c.geometry = std::move(geometry);
  c.time = time;
  c.histograms.assign(static_cast<size_t>(c.num_measurements()) * time.bins, 0.0f);
  return c;
}

void Capture::HistogramsFromRawCounts() {
  histograms.resize(raw_counts.size());
  for (size_t i = 0; i < raw_counts.size(); ++i) histograms[i] = static_cast<float>(raw_counts[i]);
}

Status Capture::Validate() const {
  UMBRA_RETURN_IF_ERROR(geometry.Validate());
  UMBRA_RETURN_IF_ERROR(time.Validate());
  const size_t expected = static_cast<size_t>(num_measurements()) * time.bins;
  if (histograms.size() != expected)
    return InvalidArgumentError(
        fmt::format("capture: {} histogram values, expected {} ({} measurements x {} bins)",
                    histograms.size(), expected, num_measurements(), time.bins));
  if (!raw_counts.empty() && raw_counts.size() != expected)
    return InvalidArgumentError(
        fmt::format("capture: {} raw counts, expected {}", raw_counts.size(), expected));
  if (sensor_model) UMBRA_RETURN_IF_ERROR(sensor_model->Validate());
  for (std::int32_t m : acquisition_order)
    if (m < 0 || m >= num_measurements())
      return InvalidArgumentError(fmt::format("capture: acquisition order names measurement {}", m));
  return Status::Ok();
}

}  // namespace umbra
