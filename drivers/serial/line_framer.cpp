#include "drivers/serial/line_framer.h"

namespace umbra::drivers {

std::optional<std::string> LineFramer::Next() {
  overflow_ = false;
  const size_t nl = buffer_.find('\n');
  if (nl == std::string::npos) {
    if (buffer_.size() > max_line_) {
      std::string line = std::move(buffer_);
      buffer_.clear();
      overflow_ = true;
      return line;
    }
    return std::nullopt;
  }
  std::string line = buffer_.substr(0, nl);
  buffer_.erase(0, nl + 1);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line.size() > max_line_) overflow_ = true;
  return line;
}

}  // namespace umbra::drivers
