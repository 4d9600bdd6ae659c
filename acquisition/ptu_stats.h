// One streaming pass over a PTU file: counts of photons per channel, syncs, markers and overflows, and
// the first and last photons with their true times (`umbra info FILE.ptu`).
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "acquisition/ptu_file.h"
#include "core/status.h"

namespace umbra::acquisition {

struct PhotonTime {
  std::uint64_t record = 0;  // index in the file
  int channel = 0;           // as PicoQuant's demos number it
  std::uint64_t time = 0;    // unwrapped timetag (T2) or nsync (T3)
  std::uint16_t dtime = 0;   // T3
  // True time: T2 timetag x global resolution; T3 nsync x sync period + dtime x resolution.
  double time_ps = 0.0;
};

struct PtuStats {
  std::uint64_t records = 0;
  std::uint64_t photons = 0;              // events on input channels (sync and special records excluded)
  std::uint64_t syncs = 0;                // T2 sync records
  std::uint64_t markers = 0;              // marker records
  std::uint64_t overflows = 0;            // wrap periods (counted overflow records by their count)
  std::uint64_t overflow_records = 0;     // overflow records
  std::map<int, std::uint64_t> channels;  // channel -> photons
  std::optional<PhotonTime> first_photon, last_photon;
};

// Reads every record from the reader's current position in chunks of `chunk_records` (bounded memory).
// An invalid record is an error naming its byte offset.
Result<PtuStats> ScanPtu(PtuReader& reader, size_t chunk_records = 1 << 16);

// The summary of DESIGN.md section 6 (`umbra info --json FILE.ptu`), plus the record format's name.
nlohmann::json PtuSummaryJson(const PtuInfo& info, const PtuStats& stats);

// Opens, scans and summarises a PTU file: the keys of DESIGN.md section 6 (`umbra info --json FILE.ptu`).
Result<nlohmann::json> DescribePtu(const std::string& path);

}  // namespace umbra::acquisition
