// The one "read until the reply is complete or the deadline passes" loop of the serial galvo drivers, timed
// on the injected clock (drivers/clock.h) so that tests and simulations can run it on a manual clock.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "core/status.h"
#include "drivers/clock.h"

namespace umbra::drivers {

// What the loop reads and how it decodes. `read(timeout_ms)` returns what arrives within timeout_ms, "" when
// nothing did (SerialLink::ReadSome); `feed` hands those bytes to the decoder; `next` yields a complete
// reply, an error (garbage) or nothing yet; `late` is the error once the deadline has passed (no reply, an
// incomplete one).
struct ReplyReader {
  std::function<Result<std::string>(int timeout_ms)> read;
  std::function<void(std::string_view bytes)> feed;
  std::function<Result<std::optional<std::string>>()> next;
  std::function<Status()> late;
};

// The first complete reply within `timeout_ms` of `clock` time. A read that returns nothing has waited out
// the rest of the time, so the reply is late on any clock (a manual clock stands still while the port is
// silent). `read` is never asked for 0 ms (libserialport's "wait forever").
Result<std::string> ReadUntilDeadline(Clock& clock, int timeout_ms, const ReplyReader& reader);

}  // namespace umbra::drivers
