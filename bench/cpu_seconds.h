// CPU seconds of this process, all threads together (user + system): on a shared machine wall time
// overstates a benchmark's cost, CPU time does not.
#pragma once

#include <sys/resource.h>

namespace umbra::bench {

inline double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace umbra::bench
