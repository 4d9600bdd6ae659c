// Helpers for the acquisition tests: synthetic PTU files built with the library's own encoder.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "acquisition/ptu_file.h"
#include "core/tttr/event_codec.h"

namespace umbra::acquisition::testing {

// Records for `events` in `format` (overflows inserted as needed).
inline std::vector<std::uint32_t> Encode(const tttr::RecordFormat& format,
                                         const std::vector<tttr::Event>& events) {
  tttr::EventEncoder enc(format);
  std::vector<std::uint32_t> out;
  for (const tttr::Event& e : events) {
    const Status s = enc.Append(e, &out);
    if (!s.ok()) ADD_FAILURE() << s.ToString();
  }
  return out;
}

inline tttr::Event Photon(std::uint64_t time, int channel, std::uint16_t dtime = 0) {
  tttr::Event e;
  e.kind = tttr::RecordKind::kPhoton;
  e.time = time;
  e.channel = channel;
  e.dtime = dtime;
  return e;
}

inline tttr::Event Marker(std::uint64_t time, std::uint16_t bits) {
  tttr::Event e;
  e.kind = tttr::RecordKind::kMarker;
  e.time = time;
  e.markers = bits;
  return e;
}

inline tttr::Event Sync(std::uint64_t time) {
  tttr::Event e;
  e.kind = tttr::RecordKind::kSync;
  e.time = time;
  return e;
}

// Writes a PTU with `records`; T3 files get a 100 ns sync period and 64 ps dtime resolution.
inline void WriteTestPtu(const std::string& path, std::uint32_t code,
                         const std::vector<std::uint32_t>& records, double global_resolution_s = 100e-9,
                         double resolution_s = 64e-12) {
  const tttr::RecordFormat f = *tttr::FindRecordFormat(code);
  const Status s = WritePtuFile(
      path, MakePtuHeader(f, global_resolution_s, resolution_s, 1.0 / global_resolution_s), records);
  if (!s.ok()) ADD_FAILURE() << s.ToString();
}

// All records of the PTU file at `path` (a test failure, and none, when it cannot be read).
inline std::vector<std::uint32_t> ReadPtuRecords(const std::string& path) {
  auto reader = PtuReader::Open(path);
  if (!reader.ok()) {
    ADD_FAILURE() << reader.status().ToString();
    return {};
  }
  std::vector<std::uint32_t> all((*reader)->info().num_records);
  const auto n = (*reader)->Read(all);
  if (!n.ok() || *n != all.size()) ADD_FAILURE() << path << ": short read";
  return all;
}

}  // namespace umbra::acquisition::testing
