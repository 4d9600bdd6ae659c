#include "tests/acquisition/fuzz/ptu_fuzz_target.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "acquisition/phu_file.h"
#include "acquisition/ptu_file.h"
#include "acquisition/t2_histogrammer.h"
#include "acquisition/t3_histogrammer.h"
#include "core/tttr/event_codec.h"
#include "core/tttr/record_codec.h"

namespace umbra::acquisition::fuzz {
namespace {

void Check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz invariant broken: %s\n", what);
    std::abort();
  }
}

// Small limits so that the fuzzer explores rather than allocates.
HeaderLimits FuzzLimits() {
  HeaderLimits l;
  l.max_tag_payload_bytes = 1 << 16;
  l.max_header_bytes = 1 << 20;
  l.max_tags = 4096;
  return l;
}

void DecodeRawRecords(const std::uint8_t* data, size_t size) {
  for (const tttr::RecordFormat& f : tttr::KnownRecordFormats()) {
    tttr::EventDecoder dec(f);
    for (size_t i = 0; i + 4 <= size && i < 4096; i += 4) {
      std::uint32_t r;
      std::memcpy(&r, data + i, 4);
      const tttr::RawRecord raw = tttr::DecodeRecord(f.layout, r);
      if (raw.kind != tttr::RecordKind::kInvalid) {
        const auto back = tttr::EncodeRecord(f.layout, raw);
        Check(back.ok() && *back == r, "valid record does not encode back to itself");
      }
      const std::uint64_t before = dec.overflows();
      dec.Decode(std::span<const std::uint32_t>(&r, 1), [](const tttr::Event&) {});
      Check(dec.overflows() >= before, "overflow count went backwards");
    }
  }
}

}  // namespace

Status FuzzPtuBytes(const std::uint8_t* data, size_t size) {
  DecodeRawRecords(data, size);
  const MemoryByteSource source(data, size);
  PhuLimits phu_limits;
  phu_limits.max_bins = 1 << 16;
  phu_limits.max_curves = 64;
  (void)ParsePhu(source, "fuzz.phu", phu_limits);

  const Result<PtuInfo> info = ReadPtuInfo(source, "fuzz.ptu", FuzzLimits());
  if (!info.ok()) return info.status();
  Check(info->data_offset + 4 * info->num_records == size, "record count does not match the file size");
  std::vector<std::uint32_t> records(static_cast<size_t>(info->num_records));
  if (!records.empty()) std::memcpy(records.data(), data + info->data_offset, records.size() * 4);
  if (info->is_t3()) {
    T3HistogramOptions o;
    o.bins = 64;
    o.channels = {0, 1};
    o.points.delimiter = PointDelimiter::kMarker;
    o.points.max_storage_bytes = 1 << 22;
    auto h = T3Histogrammer::Create(info->format, info->global_resolution_s, info->resolution_s, o);
    Check(h.ok(), "T3 histogrammer refused a valid header");
    const Status s = h->Feed(records);
    h->Finish();
    const HistogramSummary& sum = h->summary();
    Check(sum.records <= records.size(), "more records counted than fed");
    if (!s.ok()) return s;
  } else {
    T2HistogramOptions o;
    o.bins = 64;
    auto h = T2Histogrammer::Create(info->format, info->global_resolution_s, o);
    Check(h.ok(), "T2 histogrammer refused a valid header");
    const Status s = h->Feed(records);
    Check(h->summary().counted + h->summary().out_of_window <= h->summary().events,
          "more counts than events");
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

}  // namespace umbra::acquisition::fuzz
