#include "acquisition/ptu_stats.h"

#include <fmt/format.h>
#include <vector>

#include "core/tttr/event_codec.h"

namespace umbra::acquisition {

Result<PtuStats> ScanPtu(PtuReader& reader, size_t chunk_records) {
  const PtuInfo& info = reader.info();
  PtuStats stats;
  tttr::EventDecoder decoder(info.format);
  std::vector<std::uint32_t> buffer(chunk_records == 0 ? 1 : chunk_records);
  const double global_ps = info.global_resolution_s * 1e12;
  const double dtime_ps = info.resolution_s * 1e12;
  for (;;) {
    const std::uint64_t base = reader.next_record();
    UMBRA_ASSIGN_OR_RETURN(const size_t n, reader.Read(buffer));
    if (n == 0) break;
    std::uint64_t index = base;
    const size_t used =
        decoder.Decode(std::span<const std::uint32_t>(buffer.data(), n), [&](const tttr::Event& e) {
          switch (e.kind) {
            case tttr::RecordKind::kPhoton: {
              ++stats.photons;
              ++stats.channels[e.channel];
              PhotonTime p{
                  index, e.channel, e.time, e.dtime,
                  static_cast<double>(e.time) * global_ps + (info.is_t3() ? e.dtime * dtime_ps : 0.0)};
              if (!stats.first_photon) stats.first_photon = p;
              stats.last_photon = p;
              break;
            }
            case tttr::RecordKind::kSync:
              ++stats.syncs;
              break;
            case tttr::RecordKind::kMarker:
              ++stats.markers;
              break;
            case tttr::RecordKind::kOverflow:
              ++stats.overflow_records;
              break;
            case tttr::RecordKind::kInvalid:
              break;
          }
          ++index;
        });
    stats.records += used;
    if (used < n) {
      return FormatError(fmt::format("{}: byte {}: record {}: 0x{:08x} is not a valid {} record", info.path,
                                     info.record_offset(base + used), base + used, buffer[used],
                                     info.format.name));
    }
  }
  stats.overflows = decoder.overflows();
  return stats;
}

nlohmann::json PtuSummaryJson(const PtuInfo& info, const PtuStats& stats) {
  nlohmann::json channels = nlohmann::json::object();
  for (const auto& [c, n] : stats.channels) channels[std::to_string(c)] = n;
  nlohmann::json j = {
      {"file", info.path},
      {"format", "ptu"},
      {"record_type", tttr::RecordTypeHex(info.format.code)},
      {"record_format", info.format.name},
      {"mode", info.is_t3() ? "T3" : "T2"},
      {"records", stats.records},
      {"photons", stats.photons},
      {"syncs", stats.syncs},
      {"markers", stats.markers},
      {"overflows", stats.overflows},
      {"overflow_records", stats.overflow_records},
      {"global_resolution_s", info.global_resolution_s},
      {"resolution_s", info.resolution_s},
      {"sync_rate_hz", info.sync_rate_hz},
      {"channels", channels},
      {"first_photon_time_ps",
       stats.first_photon ? nlohmann::json(stats.first_photon->time_ps) : nlohmann::json()},
      {"last_photon_time_ps",
       stats.last_photon ? nlohmann::json(stats.last_photon->time_ps) : nlohmann::json()},
  };
  return j;
}

Result<nlohmann::json> DescribePtu(const std::string& path) {
  UMBRA_ASSIGN_OR_RETURN(auto reader, PtuReader::Open(path));
  UMBRA_ASSIGN_OR_RETURN(const PtuStats stats, ScanPtu(*reader));
  return PtuSummaryJson(reader->info(), stats);
}

}  // namespace umbra::acquisition
