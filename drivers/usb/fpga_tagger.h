// A TimeTagger for USB FPGA time taggers speaking UTT/1 (fpga_tagger_protocol.h) over a UsbTransport:
// records arrive on a bulk endpoint as 32-bit words in the generic (MultiHarp) T2/T3 layout.
#pragma once

#include <memory>

#include "drivers/backend.h"
#include "drivers/time_tagger.h"
#include "drivers/usb/usb_transport.h"

namespace umbra::drivers {

struct FpgaTaggerOptions {
  int command_timeout_ms = 500;
  int read_timeout_ms = 20;     // one bulk read of the record endpoint
  size_t read_bytes = 1 << 16;  // per bulk read
};

// Handshakes (GET_VERSION must answer 1) and reads the device description.
Result<std::unique_ptr<TimeTagger>> OpenFpgaTagger(std::unique_ptr<UsbTransport> transport,
                                                   const FpgaTaggerOptions& options = {});

// The registry entry of `usb:` taggers (drivers/registry.cpp).
Backend FpgaTaggerBackend();

}  // namespace umbra::drivers
