#include "drivers/device_listing.h"

#include <fmt/format.h>

#include "drivers/picoquant/picoquant_tagger.h"

namespace umbra::drivers {

namespace {
// The vendor library that drives a PicoQuant product id.
const char* PicoQuantLibraryFor(uint16_t pid) {
  switch (pid) {
    case 0x0003:
      return "phlib";
    case 0x0004:
    case 0x0009:
      return "hhlib";
    case 0x0013:
      return "mhlib";
    default:
      return nullptr;
  }
}
}  // namespace

MachineScan ScanMachine() {
  MachineScan scan;
  scan.serial_ports = ListSerialPorts();
  scan.usb_devices = ListUsbDevices();
  for (PicoQuantFamily f :
       {PicoQuantFamily::kMultiHarp, PicoQuantFamily::kHydraHarp, PicoQuantFamily::kPicoHarp})
    scan.picoquant_libraries.emplace_back(PicoQuantLibraryName(f), FindPicoQuantLibrary(f));
  return scan;
}

std::vector<FoundDevice> FoundDevices(const MachineScan& scan, bool all_usb) {
  std::vector<FoundDevice> out;
  out.push_back({DeviceKind::kGalvo, "sim", "simulated galvo"});
  out.push_back({DeviceKind::kTagger, "sim:scene=builtin:T",
                 "simulated time tagger (any scene: scene=PATH.ply|builtin:NAME)"});
  for (const SerialPortInfo& p : scan.serial_ports) {
    std::string what = p.description.empty() ? "serial port" : p.description;
    if (p.usb_vid >= 0)
      what += fmt::format(" (USB 0x{:04x}:0x{:04x}{})", p.usb_vid, p.usb_pid,
                          p.usb_serial.empty() ? "" : " " + p.usb_serial);
    out.push_back({DeviceKind::kGalvo, "serial:" + p.path + "?protocol=udac|optotune", what});
  }
  std::map<std::string, int> index;  // per library: the vendor library numbers devices 0, 1, ...
  for (const UsbDeviceInfo& d : scan.usb_devices) {
    if (d.vid != kPicoQuantVendorId) {
      if (all_usb)
        out.push_back({DeviceKind::kTagger, fmt::format("usb:0x{:04x}:0x{:04x}", d.vid, d.pid),
                       fmt::format("USB device (bus {} address {})", d.bus, d.address)});
      continue;
    }
    const char* lib = PicoQuantLibraryFor(d.pid);
    const std::string where =
        fmt::format("bus {} address {}{}", d.bus, d.address, d.serial.empty() ? "" : ", serial " + d.serial);
    if (lib)
      out.push_back({DeviceKind::kTagger, fmt::format("picoquant:{}?device={}", lib, index[lib]++),
                     fmt::format("{} ({})", d.name, where)});
    else
      out.push_back({DeviceKind::kTagger, fmt::format("usb:0x{:04x}:0x{:04x}", d.vid, d.pid),
                     fmt::format("{} ({})", d.name, where)});
  }
  return out;
}

nlohmann::json DevicesToJson(const MachineScan& scan, bool all_usb) {
  nlohmann::json devices = nlohmann::json::array();
  for (const FoundDevice& d : FoundDevices(scan, all_usb))
    devices.push_back(
        {{"kind", DeviceKindName(d.kind)}, {"connection", d.connection}, {"description", d.description}});
  nlohmann::json backends = nlohmann::json::array();
  for (const Backend& b : Backends()) {
    nlohmann::json caps = nlohmann::json::array();
    for (const Capability& c : b.capabilities) caps.push_back(CapabilityToJson(c));
    nlohmann::json j = {{"kind", DeviceKindName(b.kind)},
                        {"scheme", b.scheme},
                        {"summary", b.summary},
                        {"example", b.example},
                        {"capabilities", caps}};
    if (!b.protocol.empty()) j["protocol"] = b.protocol;
    backends.push_back(j);
  }
  nlohmann::json libs = nlohmann::json::object();
  for (const auto& [name, path] : scan.picoquant_libraries)
    libs[name] = path.empty() ? nlohmann::json() : nlohmann::json(path);
  return {{"devices", devices}, {"backends", backends}, {"picoquant_libraries", libs}};
}

}  // namespace umbra::drivers
