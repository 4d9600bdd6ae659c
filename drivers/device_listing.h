// What `umbra devices` shows: every backend with its capabilities (straight from the registry's data, no
// per-driver code) and the devices found on this machine: the simulated ones always, serial ports
// (libserialport), PicoQuant USB devices by name, and which PicoQuant vendor libraries can be loaded.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "drivers/registry.h"
#include "drivers/serial/serial_link.h"
#include "drivers/usb/usb_transport.h"

namespace umbra::drivers {

struct FoundDevice {
  DeviceKind kind = DeviceKind::kGalvo;
  std::string connection;  // a connection string that opens it (protocol left to the user for serial)
  std::string description;
};

// What was probed, so tests can feed their own lists.
struct MachineScan {
  std::vector<SerialPortInfo> serial_ports;
  std::vector<UsbDeviceInfo> usb_devices;
  std::vector<std::pair<std::string, std::string>> picoquant_libraries;  // (mhlib|hhlib|phlib, path or "")
};
MachineScan ScanMachine();

// `all_usb`: also every non-PicoQuant USB device, as usb:VID:PID (candidates for the UTT/1 backend).
std::vector<FoundDevice> FoundDevices(const MachineScan& scan, bool all_usb = false);

// {"devices": [...], "backends": [{kind, scheme, protocol, summary, example, capabilities: [...]}],
//  "picoquant_libraries": {"mhlib": path|null, ...}}
nlohmann::json DevicesToJson(const MachineScan& scan, bool all_usb = false);

}  // namespace umbra::drivers
