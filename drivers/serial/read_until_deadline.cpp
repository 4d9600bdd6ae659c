#include "drivers/serial/read_until_deadline.h"

#include <cmath>

namespace umbra::drivers {

Result<std::string> ReadUntilDeadline(Clock& clock, int timeout_ms, const ReplyReader& reader) {
  const double start_s = clock.NowSeconds();
  while (true) {
    UMBRA_ASSIGN_OR_RETURN(std::optional<std::string> reply, reader.next());
    if (reply) return *std::move(reply);
    // Whole milliseconds left; the 1e-6 ms keeps the round-off of a clock in seconds from losing one.
    const double left_ms = std::floor(timeout_ms - (clock.NowSeconds() - start_s) * 1e3 + 1e-6);
    if (left_ms < 1) return reader.late();
    UMBRA_ASSIGN_OR_RETURN(std::string bytes, reader.read(int(left_ms)));
    if (bytes.empty()) return reader.late();
    reader.feed(bytes);
  }
}

}  // namespace umbra::drivers
