// The USB seam: time-tagger drivers talk to a UsbTransport (bulk endpoints), implemented over libusb for
// real devices and by fake devices in tests. Also discovery by VID/PID (PicoQuant devices by name) and
// hot-unplug detection by comparing enumerations.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/status.h"

namespace umbra::drivers {

class UsbTransport {
 public:
  virtual ~UsbTransport() = default;
  virtual std::string Describe() const = 0;  // "usb:0x0e0d:0x0013 (bus 1 address 4)"
  // NotFound when the device has gone (unplugged), Timeout when the transfer did not complete.
  virtual Status BulkWrite(uint8_t endpoint, std::string_view bytes, int timeout_ms) = 0;
  // Up to `max_bytes`; "" when nothing arrived within timeout_ms. NotFound when the device has gone.
  virtual Result<std::string> BulkRead(uint8_t endpoint, size_t max_bytes, int timeout_ms) = 0;
};

// Parses "VID:PID[:SERIAL]" (hex, with or without 0x).
struct UsbAddress {
  uint16_t vid = 0;
  uint16_t pid = 0;
  std::string serial;  // empty: the first matching device
};
Result<UsbAddress> ParseUsbAddress(const std::string& text);

// Opens the first device matching `address` and claims `interface_number`.
Result<std::unique_ptr<UsbTransport>> OpenLibusbTransport(const UsbAddress& address,
                                                          int interface_number = 0);

struct UsbDeviceInfo {
  uint16_t vid = 0;
  uint16_t pid = 0;
  int bus = 0;
  int address = 0;
  std::string serial;  // when readable without special permissions
  std::string name;    // known model name ("PicoQuant MultiHarp 150/160"), else ""
  bool operator==(const UsbDeviceInfo& o) const {
    return vid == o.vid && pid == o.pid && bus == o.bus && address == o.address;
  }
};

inline constexpr uint16_t kPicoQuantVendorId = 0x0E0D;
// The model of a PicoQuant product id ("PicoHarp 300", ...), or "" when unknown.
std::string PicoQuantModelName(uint16_t pid);

// Every USB device libusb sees (names filled in for known ones). Empty when libusb cannot initialise.
std::vector<UsbDeviceInfo> ListUsbDevices();

struct UsbChanges {
  std::vector<UsbDeviceInfo> arrived;
  std::vector<UsbDeviceInfo> departed;
};
UsbChanges DiffUsbDevices(const std::vector<UsbDeviceInfo>& before, const std::vector<UsbDeviceInfo>& after);

// Watches for devices matching a VID (and PID when non-zero) coming and going, by polling an enumerator
// (ListUsbDevices for real, a scripted list in tests). Works on every libusb platform, hotplug or not.
class UsbWatcher {
 public:
  using Enumerator = std::function<std::vector<UsbDeviceInfo>()>;
  UsbWatcher(uint16_t vid, uint16_t pid, Enumerator enumerate = ListUsbDevices);
  UsbChanges Poll();
  const std::vector<UsbDeviceInfo>& present() const { return present_; }

 private:
  std::vector<UsbDeviceInfo> Matching();
  uint16_t vid_, pid_;
  Enumerator enumerate_;
  std::vector<UsbDeviceInfo> present_;
};

}  // namespace umbra::drivers
