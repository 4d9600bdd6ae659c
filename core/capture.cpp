#include "core/capture.h"

#include <fmt/format.h>

#include <cmath>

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
  for (size_t i = 0; i < histograms.size(); ++i)
    if (!(std::abs(histograms[i]) <= kMaxHistogramValue))
      return InvalidArgumentError(
          fmt::format("capture: histogram value {} (measurement {}, bin {}) is not finite "
                      "within +-{:g}",
                      histograms[i], i / time.bins, i % time.bins, kMaxHistogramValue));
  if (sensor_model) {
    UMBRA_RETURN_IF_ERROR(sensor_model->Validate());
    if (!sensor_model->gain.empty() && sensor_model->gain.size() != static_cast<size_t>(num_measurements()))
      return InvalidArgumentError(fmt::format("capture: the sensor model has {} gains for {} measurements",
                                              sensor_model->gain.size(), num_measurements()));
  }
  // One or more whole passes over the scan (repeats): every measurement the same number of times.
  if (!acquisition_order.empty()) {
    const size_t n = static_cast<size_t>(num_measurements());
    if (acquisition_order.size() % n != 0)
      return InvalidArgumentError(fmt::format(
          "capture: acquisition order has {} steps, not a whole number of passes over {} measurements",
          acquisition_order.size(), n));
    std::vector<size_t> times(n, 0);
    for (std::int32_t m : acquisition_order) {
      if (m < 0 || m >= num_measurements())
        return InvalidArgumentError(fmt::format("capture: acquisition order names measurement {}", m));
      ++times[static_cast<size_t>(m)];
    }
    const size_t passes = acquisition_order.size() / n;
    for (size_t m = 0; m < n; ++m)
      if (times[m] != passes)
        return InvalidArgumentError(fmt::format(
            "capture: acquisition order takes measurement {} {} times in {} passes", m, times[m], passes));
  }
  return Status::Ok();
}

}  // namespace umbra
