// Connection strings (DESIGN.md section 4) name a device backend and its settings:
//   sim                                   sim,settle_ms=2              sim:scene=builtin:T,seed=7
//   serial:/dev/ttyUSB0?baud=115200&protocol=optotune
//   usb:0x0e0d:0x0013[:SERIAL][?key=value&...]
//   picoquant:mhlib?device=0
// Grammar: SCHEME [(':' | ',') REST]. For `sim` REST is a comma-separated key=value list; for every other
// scheme REST is TARGET ['?' key=value ('&' key=value)*].
#pragma once

#include <map>
#include <string>

#include "core/status.h"

namespace umbra::drivers {

struct ConnectionString {
  std::string text;    // as given
  std::string scheme;  // "sim", "serial", "usb", "picoquant"
  std::string target;  // "/dev/ttyUSB0", "0x0e0d:0x0013", "mhlib"; empty for sim
  std::map<std::string, std::string> params;
};

// Errors name the string and the problem: "connection 'serial:?baud=1': missing the port path".
Result<ConnectionString> ParseConnectionString(const std::string& text);

}  // namespace umbra::drivers
