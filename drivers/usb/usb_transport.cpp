#include "drivers/usb/usb_transport.h"

#include <fmt/format.h>
#include <libusb.h>

#include <algorithm>
#include <charconv>

namespace umbra::drivers {

namespace {

bool ParseHex16(std::string text, uint16_t* v) {
  if (text.rfind("0x", 0) == 0 || text.rfind("0X", 0) == 0) text = text.substr(2);
  if (text.empty() || text.size() > 4) return false;
  auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), *v, 16);
  return ec == std::errc() && p == text.data() + text.size();
}

Status LibusbStatus(int code, const std::string& device, const std::string& what) {
  const std::string msg = fmt::format("{}: {} failed ({})", device, what, libusb_error_name(code));
  if (code == LIBUSB_ERROR_NO_DEVICE)
    return NotFoundError(fmt::format("{}: device disconnected during {}", device, what));
  if (code == LIBUSB_ERROR_TIMEOUT) return TimeoutError(msg);
  return IoError(msg);
}

std::string ReadSerial(libusb_device* dev, const libusb_device_descriptor& d) {
  if (d.iSerialNumber == 0) return "";
  libusb_device_handle* h = nullptr;
  if (libusb_open(dev, &h) != 0) return "";
  unsigned char buffer[128] = {0};
  const int n = libusb_get_string_descriptor_ascii(h, d.iSerialNumber, buffer, sizeof buffer);
  libusb_close(h);
  return n > 0 ? std::string(reinterpret_cast<char*>(buffer), size_t(n)) : "";
}

class LibusbTransport : public UsbTransport {
 public:
  LibusbTransport(libusb_context* ctx, libusb_device_handle* handle, int interface_number, std::string name)
      : ctx_(ctx), handle_(handle), interface_(interface_number), name_(std::move(name)) {}
  ~LibusbTransport() override {
    libusb_release_interface(handle_, interface_);
    libusb_close(handle_);
    libusb_exit(ctx_);
  }
  std::string Describe() const override { return name_; }

  Status BulkWrite(uint8_t endpoint, std::string_view bytes, int timeout_ms) override {
    int done = 0;
    std::string copy(bytes);
    const int rc = libusb_bulk_transfer(handle_, endpoint, reinterpret_cast<unsigned char*>(copy.data()),
                                        int(copy.size()), &done, unsigned(timeout_ms));
    if (rc != 0) return LibusbStatus(rc, name_, fmt::format("bulk write to endpoint 0x{:02x}", endpoint));
    if (size_t(done) != bytes.size())
      return TimeoutError(
          fmt::format("{}: wrote {} of {} bytes to endpoint 0x{:02x}", name_, done, bytes.size(), endpoint));
    return Status::Ok();
  }

  Result<std::string> BulkRead(uint8_t endpoint, size_t max_bytes, int timeout_ms) override {
    std::string buffer(max_bytes, '\0');
    int done = 0;
    const int rc = libusb_bulk_transfer(handle_, endpoint, reinterpret_cast<unsigned char*>(buffer.data()),
                                        int(max_bytes), &done, unsigned(timeout_ms));
    if (rc == LIBUSB_ERROR_TIMEOUT) return buffer.substr(0, size_t(done));
    if (rc != 0) return LibusbStatus(rc, name_, fmt::format("bulk read from endpoint 0x{:02x}", endpoint));
    buffer.resize(size_t(done));
    return buffer;
  }

 private:
  libusb_context* ctx_;
  libusb_device_handle* handle_;
  int interface_;
  std::string name_;
};

}  // namespace

Result<UsbAddress> ParseUsbAddress(const std::string& text) {
  UsbAddress a;
  const size_t c1 = text.find(':');
  const size_t c2 = c1 == std::string::npos ? std::string::npos : text.find(':', c1 + 1);
  if (c1 == std::string::npos || !ParseHex16(text.substr(0, c1), &a.vid) ||
      !ParseHex16(text.substr(c1 + 1, c2 == std::string::npos ? std::string::npos : c2 - c1 - 1), &a.pid))
    return InvalidArgumentError(
        fmt::format("usb:{}: expected VID:PID[:SERIAL] with hexadecimal ids, e.g. usb:0x0e0d:0x0013", text));
  if (c2 != std::string::npos) a.serial = text.substr(c2 + 1);
  return a;
}

std::string PicoQuantModelName(uint16_t pid) {
  switch (pid) {
    case 0x0003:
      return "PicoHarp 300";
    case 0x0004:
      return "HydraHarp 400";
    case 0x0009:
      return "HydraHarp 400 (USB 3.0)";
    case 0x0013:
      return "MultiHarp 150/160";
    default:
      return "";
  }
}

std::vector<UsbDeviceInfo> ListUsbDevices() {
  std::vector<UsbDeviceInfo> out;
  libusb_context* ctx = nullptr;
  if (libusb_init(&ctx) != 0) return out;
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(ctx, &list);
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor d{};
    if (libusb_get_device_descriptor(list[i], &d) != 0) continue;
    UsbDeviceInfo info;
    info.vid = d.idVendor, info.pid = d.idProduct;
    info.bus = libusb_get_bus_number(list[i]), info.address = libusb_get_device_address(list[i]);
    if (d.idVendor == kPicoQuantVendorId) {
      const std::string model = PicoQuantModelName(d.idProduct);
      info.name =
          "PicoQuant " + (model.empty() ? fmt::format("device (product 0x{:04x})", d.idProduct) : model);
      info.serial = ReadSerial(list[i], d);
    }
    out.push_back(std::move(info));
  }
  if (n >= 0) libusb_free_device_list(list, 1);
  libusb_exit(ctx);
  return out;
}

Result<std::unique_ptr<UsbTransport>> OpenLibusbTransport(const UsbAddress& a, int interface_number) {
  const std::string want =
      fmt::format("usb:0x{:04x}:0x{:04x}{}", a.vid, a.pid, a.serial.empty() ? "" : ":" + a.serial);
  libusb_context* ctx = nullptr;
  if (const int rc = libusb_init(&ctx); rc != 0) return LibusbStatus(rc, want, "libusb initialisation");
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(ctx, &list);
  libusb_device_handle* handle = nullptr;
  std::string name;
  Status last = NotFoundError(fmt::format("{}: no such USB device is connected", want));
  for (ssize_t i = 0; i < n && !handle; ++i) {
    libusb_device_descriptor d{};
    if (libusb_get_device_descriptor(list[i], &d) != 0 || d.idVendor != a.vid || d.idProduct != a.pid)
      continue;
    libusb_device_handle* h = nullptr;
    if (const int rc = libusb_open(list[i], &h); rc != 0) {
      last = LibusbStatus(rc, want, "open (check the udev rule gives you access)");
      continue;
    }
    if (!a.serial.empty() && ReadSerial(list[i], d) != a.serial) {
      libusb_close(h);
      continue;
    }
    libusb_set_auto_detach_kernel_driver(h, 1);
    if (const int rc = libusb_claim_interface(h, interface_number); rc != 0) {
      last = LibusbStatus(rc, want, fmt::format("claiming interface {}", interface_number));
      libusb_close(h);
      continue;
    }
    handle = h;
    name = fmt::format("{} (bus {} address {})", want, libusb_get_bus_number(list[i]),
                       libusb_get_device_address(list[i]));
  }
  if (n >= 0) libusb_free_device_list(list, 1);
  if (!handle) {
    libusb_exit(ctx);
    return last;
  }
  return std::unique_ptr<UsbTransport>(new LibusbTransport(ctx, handle, interface_number, name));
}

UsbChanges DiffUsbDevices(const std::vector<UsbDeviceInfo>& before, const std::vector<UsbDeviceInfo>& after) {
  UsbChanges c;
  for (const UsbDeviceInfo& d : after)
    if (std::find(before.begin(), before.end(), d) == before.end()) c.arrived.push_back(d);
  for (const UsbDeviceInfo& d : before)
    if (std::find(after.begin(), after.end(), d) == after.end()) c.departed.push_back(d);
  return c;
}

UsbWatcher::UsbWatcher(uint16_t vid, uint16_t pid, Enumerator enumerate)
    : vid_(vid), pid_(pid), enumerate_(std::move(enumerate)) {
  present_ = Matching();
}

std::vector<UsbDeviceInfo> UsbWatcher::Matching() {
  std::vector<UsbDeviceInfo> out;
  for (const UsbDeviceInfo& d : enumerate_())
    if (d.vid == vid_ && (pid_ == 0 || d.pid == pid_)) out.push_back(d);
  return out;
}

UsbChanges UsbWatcher::Poll() {
  std::vector<UsbDeviceInfo> now = Matching();
  UsbChanges c = DiffUsbDevices(present_, now);
  present_ = std::move(now);
  return c;
}

}  // namespace umbra::drivers
