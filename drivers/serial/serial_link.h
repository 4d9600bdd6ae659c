// A serial port through libserialport: open with a baud rate (8N1, no flow control), timed writes and reads.
// The galvo drivers speak their protocols over it; tests run it against a controller on a pseudo-terminal.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/status.h"

struct sp_port;

namespace umbra::drivers {

class SerialLink {
 public:
  // NotFound when the port does not exist, IoError when it cannot be opened or configured.
  static Result<std::unique_ptr<SerialLink>> Open(const std::string& path, int baud);
  ~SerialLink();
  SerialLink(const SerialLink&) = delete;
  SerialLink& operator=(const SerialLink&) = delete;

  Status Write(std::string_view bytes, int timeout_ms);
  // Whatever arrives within `timeout_ms` (returns as soon as some bytes are there); "" on timeout.
  Result<std::string> ReadSome(int timeout_ms);
  // Drops unread input (stale replies before a new request).
  Status DiscardInput();
  const std::string& path() const { return path_; }

 private:
  SerialLink(sp_port* port, std::string path) : port_(port), path_(std::move(path)) {}
  sp_port* port_;
  std::string path_;
};

struct SerialPortInfo {
  std::string path;
  std::string description;
  int usb_vid = -1;  // -1 when not a USB adapter
  int usb_pid = -1;
  std::string usb_serial;
};

// The serial ports libserialport enumerates on this machine.
std::vector<SerialPortInfo> ListSerialPorts();

}  // namespace umbra::drivers
