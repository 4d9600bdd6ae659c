// Streams of TTTR records <-> events with unwrapped times. The decoder keeps the overflow accumulator
// across calls, so a file or a device stream can be fed in chunks of any size.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/status.h"
#include "core/tttr/record_codec.h"
#include "core/tttr/record_format.h"

namespace umbra::tttr {

// One decoded record. `time` is unwrapped: overflows x wrap period + the record's time field, in units of
// the global resolution (T2: MeasDesc_GlobalResolution; T3: sync periods). True time in seconds:
// T2 time x global resolution; T3 time x global resolution + dtime x MeasDesc_Resolution.
struct Event {
  RecordKind kind = RecordKind::kPhoton;
  // Channel numbered as PicoQuant's demos print it (ptudemo.cc): PicoHarp T2/T3 the channel field,
  // HydraHarp-style T2 the field + 1 (0 is the sync), HydraHarp-style T3 the field.
  int channel = 0;
  std::uint16_t markers = 0;    // marker bits
  std::uint16_t dtime = 0;      // T3 photons
  std::uint64_t time = 0;       // unwrapped timetag (T2) or nsync (T3)
  std::uint64_t overflows = 0;  // overflow events: how many wrap periods this record stands for
  bool operator==(const Event&) const = default;
};

// Demo channel numbering for a photon's channel field, and back (-1 where the number has no field).
int DemoChannel(RecordLayout layout, std::uint8_t channel_field);
int ChannelField(RecordLayout layout, int demo_channel);

class EventDecoder {
 public:
  explicit EventDecoder(RecordFormat format) : format_(format) {}

  // Decodes `records` (in stream order) into `sink(const Event&)` until the end or the first invalid
  // record; returns how many records were consumed (== records.size() unless one was invalid).
  template <typename Sink>
  size_t Decode(std::span<const std::uint32_t> records, Sink&& sink);

  const RecordFormat& format() const { return format_; }
  std::uint64_t overflows() const { return overflows_; }  // wrap periods so far
  std::uint64_t time_offset() const { return overflows_ * format_.wrap_period; }

 private:
  RecordFormat format_;
  std::uint64_t overflows_ = 0;
};

// Turns events in time order into records, inserting the overflow records their times need (counted
// overflows where the format has them). Explicit overflow events are written as given.
class EventEncoder {
 public:
  explicit EventEncoder(RecordFormat format) : format_(format) {}
  // Appends the records for `event` to `out`; an error names the field that does not fit, or an event
  // that lies before the current overflow period.
  Status Append(const Event& event, std::vector<std::uint32_t>* out);
  std::uint64_t overflows() const { return overflows_; }

 private:
  Status AppendOverflows(std::uint64_t count, std::vector<std::uint32_t>* out);
  RecordFormat format_;
  std::uint64_t overflows_ = 0;
};

template <typename Sink>
size_t EventDecoder::Decode(std::span<const std::uint32_t> records, Sink&& sink) {
  for (size_t i = 0; i < records.size(); ++i) {
    const RawRecord raw = DecodeRecord(format_.layout, records[i]);
    Event e;
    e.kind = raw.kind;
    switch (raw.kind) {
      case RecordKind::kInvalid:
        return i;
      case RecordKind::kOverflow:
        e.overflows = OverflowCount(format_, raw);
        overflows_ += e.overflows;
        e.time = overflows_ * format_.wrap_period;
        break;
      case RecordKind::kPhoton:
        e.channel = DemoChannel(format_.layout, raw.channel);
        e.dtime = raw.dtime;
        e.time = overflows_ * format_.wrap_period + raw.time;
        break;
      case RecordKind::kMarker:
        e.markers = raw.markers;
        e.time = overflows_ * format_.wrap_period + raw.time;
        break;
      case RecordKind::kSync:
        e.time = overflows_ * format_.wrap_period + raw.time;
        break;
    }
    sink(static_cast<const Event&>(e));
  }
  return records.size();
}

}  // namespace umbra::tttr
