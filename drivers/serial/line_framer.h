// Splits a byte stream into text lines ('\n' terminated, a '\r' before it dropped). Pure: bytes in, lines
// out.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace umbra::drivers {

class LineFramer {
 public:
  explicit LineFramer(size_t max_line = 256) : max_line_(max_line) {}
  void Feed(std::string_view bytes) { buffer_.append(bytes); }
  // The next complete line without its terminator, or nullopt. A line longer than max_line is returned
  // whole with `overflow()` set, so a stream of garbage cannot grow the buffer without bound.
  std::optional<std::string> Next();
  bool overflow() const { return overflow_; }
  size_t pending() const { return buffer_.size(); }
  void Clear() { buffer_.clear(), overflow_ = false; }

 private:
  size_t max_line_;
  std::string buffer_;
  bool overflow_ = false;
};

}  // namespace umbra::drivers
