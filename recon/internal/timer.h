// Wall-clock stage timing for ReconSummary.
#pragma once

#include <chrono>

namespace umbra::recon {

class StageTimer {
 public:
  StageTimer() : start_(std::chrono::steady_clock::now()), last_(start_) {}
  // Seconds since the previous Lap (or construction).
  double Lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }
  double Total() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace umbra::recon
