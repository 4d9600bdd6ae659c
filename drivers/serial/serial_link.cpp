#include "drivers/serial/serial_link.h"

#include <fmt/format.h>
#include <libserialport.h>

namespace umbra::drivers {

namespace {

std::string LastError() {
  char* msg = sp_last_error_message();
  std::string s = msg ? msg : "unknown error";
  sp_free_error_message(msg);
  return s;
}

}  // namespace

Result<std::unique_ptr<SerialLink>> SerialLink::Open(const std::string& path, int baud) {
  sp_port* port = nullptr;
  if (sp_get_port_by_name(path.c_str(), &port) != SP_OK)
    return NotFoundError(fmt::format("serial port {}: not found ({})", path, LastError()));
  if (sp_open(port, SP_MODE_READ_WRITE) != SP_OK) {
    const std::string why = LastError();
    sp_free_port(port);
    return IoError(fmt::format("serial port {}: cannot open ({})", path, why));
  }
  std::unique_ptr<SerialLink> link(new SerialLink(port, path));
  if (sp_set_baudrate(port, baud) != SP_OK || sp_set_bits(port, 8) != SP_OK ||
      sp_set_parity(port, SP_PARITY_NONE) != SP_OK || sp_set_stopbits(port, 1) != SP_OK ||
      sp_set_flowcontrol(port, SP_FLOWCONTROL_NONE) != SP_OK)
    return IoError(fmt::format("serial port {}: cannot set {} baud 8N1 ({})", path, baud, LastError()));
  return link;
}

SerialLink::~SerialLink() {
  sp_close(port_);
  sp_free_port(port_);
}

Status SerialLink::Write(std::string_view bytes, int timeout_ms) {
  const sp_return n = sp_blocking_write(port_, bytes.data(), bytes.size(), timeout_ms);
  if (n < 0) return IoError(fmt::format("serial port {}: write failed ({})", path_, LastError()));
  if (size_t(n) != bytes.size())
    return TimeoutError(fmt::format("serial port {}: wrote {} of {} bytes within {} ms", path_, int(n),
                                    bytes.size(), timeout_ms));
  return Status::Ok();
}

Result<std::string> SerialLink::ReadSome(int timeout_ms) {
  char buffer[512];
  const sp_return n = sp_blocking_read_next(port_, buffer, sizeof buffer, timeout_ms);
  if (n < 0) return IoError(fmt::format("serial port {}: read failed ({})", path_, LastError()));
  return std::string(buffer, size_t(n));
}

Status SerialLink::DiscardInput() {
  if (sp_flush(port_, SP_BUF_INPUT) != SP_OK)
    return IoError(fmt::format("serial port {}: cannot flush input ({})", path_, LastError()));
  return Status::Ok();
}

std::vector<SerialPortInfo> ListSerialPorts() {
  std::vector<SerialPortInfo> out;
  sp_port** list = nullptr;
  if (sp_list_ports(&list) != SP_OK) return out;
  for (int i = 0; list[i]; ++i) {
    SerialPortInfo info;
    info.path = sp_get_port_name(list[i]);
    const char* d = sp_get_port_description(list[i]);
    info.description = d ? d : "";
    if (sp_get_port_transport(list[i]) == SP_TRANSPORT_USB) {
      sp_get_port_usb_vid_pid(list[i], &info.usb_vid, &info.usb_pid);
      const char* s = sp_get_port_usb_serial(list[i]);
      info.usb_serial = s ? s : "";
    }
    out.push_back(std::move(info));
  }
  sp_free_port_list(list);
  return out;
}

}  // namespace umbra::drivers
