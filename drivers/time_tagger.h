// TimeTagger: a TCSPC / time-tagging module that time-stamps detector, sync and marker events and streams
// them as 32-bit TTTR records. Records are passed on raw, in the PicoQuant layout named by record_type()
// (the PTU `TTResultFormat_TTTRRecType` code), so they can be written to PTU unchanged and decoded by the
// codecs of core/tttr (record_format.h names the types).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"
#include "core/tttr/record_format.h"

namespace umbra::drivers {

enum class TaggerMode { kT2, kT3 };
const char* TaggerModeName(TaggerMode mode);

struct TaggerConfig {
  TaggerMode mode = TaggerMode::kT3;
  int sync_divider = 1;    // 1, 2, 4, ... (the hardware's allowed values are checked by the driver)
  int binning = 0;         // T3: resolution = base resolution * 2^binning
  int sync_offset_ps = 0;  // delay of the sync input
  std::vector<int> channel_offset_ps;  // per input channel (missing entries: 0)
  std::vector<bool> channel_enabled;   // per input channel (missing entries: enabled)
  bool markers_enabled = true;         // marker inputs 1..4 (rising edge)
  Status Validate() const;
  int offset_ps(int channel) const {
    return channel < int(channel_offset_ps.size()) ? channel_offset_ps[channel] : 0;
  }
  bool enabled(int channel) const {
    return channel < int(channel_enabled.size()) ? channel_enabled[channel] : true;
  }
};

struct TaggerInfo {
  std::string model;
  std::string serial;
  int num_channels = 0;
  double base_resolution_s = 0.0;
};

struct CountRates {
  double sync_hz = 0.0;
  std::vector<double> channel_hz;
};

class TimeTagger {
 public:
  virtual ~TimeTagger() = default;

  virtual std::string Describe() const = 0;
  virtual Result<TaggerInfo> Info() = 0;
  // Applies a configuration; only between measurements.
  virtual Status Configure(const TaggerConfig& config) = 0;
  // The layout of the records ReadRecords delivers under the current configuration.
  virtual uint32_t record_type() const = 0;
  // T2: the unit of the time tags. T3: the dtime bin width.
  virtual double resolution_s() const = 0;
  // PTU MeasDesc_GlobalResolution: T2 the tag unit, T3 the (divided) sync period.
  virtual double global_resolution_s() const = 0;
  virtual Status Start() = 0;
  virtual Status Stop() = 0;
  // Appends the records available now (possibly none) to `records`. Errors: FIFO overflow (DeviceError),
  // device gone (NotFound), each naming the device.
  virtual Status ReadRecords(std::vector<uint32_t>* records) = 0;
  virtual Result<CountRates> GetCountRates() = 0;
};

}  // namespace umbra::drivers
