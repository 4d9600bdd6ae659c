// Galvo controllers on a serial port (libserialport): the UDAC/1 ASCII protocol of microcontroller DAC
// boards and the Optotune MR-E-2 in simple (text) or binary framed mode. Every failure names the device:
// "serial:/dev/ttyUSB0 (UDAC board ...): no reply to 'POS?' within 200 ms".
#pragma once

#include <memory>
#include <string>

#include "core/status.h"
#include "drivers/backend.h"
#include "drivers/clock.h"
#include "drivers/galvo_scanner.h"

namespace umbra::drivers {

struct SerialGalvoOptions {
  std::string path;  // /dev/ttyUSB0
  int baud = 115200;
  int timeout_ms = 200;          // per reply
  int settle_timeout_ms = 1000;  // WaitSettled gives up after this
  double settle_poll_ms = 0.5;   // interval between settled? polls
  bool checksum = false;         // UDAC: send and require "*HH" checksums
  double full_scale_deg = 25.0;  // Optotune: optical angle at normalised value 1
  double limit_deg = 0.0;        // > 0: narrow the controller's limits to +-limit_deg
  std::shared_ptr<Clock> clock;  // null: the system clock
  Status Validate() const;
};

enum class OptotuneMode { kSimple, kBinary };

Result<std::unique_ptr<GalvoScanner>> OpenDacGalvo(const SerialGalvoOptions& options);
Result<std::unique_ptr<GalvoScanner>> OpenOptotuneGalvo(const SerialGalvoOptions& options, OptotuneMode mode);

// The registry entries of `serial:` galvos, selected by protocol=udac / protocol=optotune
// (drivers/registry.cpp).
Backend DacGalvoBackend();
Backend OptotuneGalvoBackend();

}  // namespace umbra::drivers
