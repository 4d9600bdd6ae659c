// PointJournal: the durable record of a scan in progress. Every finished scan point is appended (its
// histogram, CRC-protected) and fsync'ed before the next point starts, so `kill -9` loses at most the point
// in progress and `umbra acquire --resume` continues from the last finished point.
//
// File layout (little endian):
//   "UMBRAJNL" | u32 version (2) | u32 n | n bytes of header JSON (plan, bins, devices, seed) | u32 crc32
//   then per point: u32 'PNT2' | u32 step | u32 measurement | u32 repeat | u32 bins | u64 photons
//                   | u64 raw_records | bins x u32 counts | u32 crc32 of everything after the magic
// A trailing partial or corrupt record (the point being written when the process died) is dropped on open.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "core/status.h"

namespace umbra::acquisition {

struct JournalPoint {
  std::uint32_t step = 0;         // position in the scan order
  std::uint32_t measurement = 0;  // measurement index in the capture
  std::uint32_t repeat = 0;
  std::uint64_t photons = 0;      // photons histogrammed for this point
  std::uint64_t raw_records = 0;  // records in the scan's raw PTU once this point was in it (0: no PTU)
  std::vector<std::uint32_t> counts;
};

class PointJournal {
 public:
  PointJournal(PointJournal&&) noexcept;
  PointJournal& operator=(PointJournal&&) noexcept;
  ~PointJournal();

  // Starts a new journal at `path`; an existing file is an error (resume it or remove it).
  static Result<PointJournal> Create(const std::string& path, const nlohmann::json& header);
  // Opens an existing journal for appending. Its header must equal `expected_header` (the same plan and
  // set-up), otherwise the resumed scan would mix two different scans. Finished points are in points().
  static Result<PointJournal> Resume(const std::string& path, const nlohmann::json& expected_header);
  // Reads a journal without opening it for writing.
  static Result<std::vector<JournalPoint>> ReadPoints(const std::string& path, nlohmann::json* header);

  // Appends one finished point and makes it durable (write + fsync) before returning.
  Status Append(const JournalPoint& point);

  const std::vector<JournalPoint>& points() const { return points_; }
  const nlohmann::json& header() const { return header_; }
  const std::string& path() const { return path_; }

 private:
  PointJournal(std::string path, int fd, nlohmann::json header, std::vector<JournalPoint> points);
  std::string path_;
  int fd_ = -1;
  nlohmann::json header_;
  std::vector<JournalPoint> points_;
};

}  // namespace umbra::acquisition
