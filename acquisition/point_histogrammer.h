// The histogram of one scan point, built on the fly from a time tagger's record stream: in T3 mode the
// dtime histogram (T3Histogrammer), in T2 mode the histogram of each photon's time since the latest sync
// record (T2Histogrammer, kSinceStart from channel 0) -- the same quantity, so a scan gives the same capture
// in either mode. The point ends after the plan's dwell time or photon count.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "acquisition/scan_plan.h"
#include "core/status.h"
#include "core/tttr/record_format.h"

namespace umbra::acquisition {

class PointHistogrammer {
 public:
  // `global_resolution_s`: T3 the sync period, T2 the timetag unit; `resolution_s`: T3 the dtime unit.
  static Result<PointHistogrammer> Create(const tttr::RecordFormat& format, double global_resolution_s,
                                          double resolution_s, const ScanPlan& plan);
  PointHistogrammer(PointHistogrammer&&) noexcept;
  PointHistogrammer& operator=(PointHistogrammer&&) noexcept;
  ~PointHistogrammer();

  Status Feed(std::span<const std::uint32_t> records);
  // The dwell time or photon count is reached.
  bool finished() const;
  // The point's histogram (plan.bins counts; the plan's channel, or every photon channel summed).
  std::vector<std::uint32_t> counts() const;
  // Photons that landed in a bin.
  std::uint64_t counted() const;

 private:
  struct Impl;
  explicit PointHistogrammer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace umbra::acquisition
