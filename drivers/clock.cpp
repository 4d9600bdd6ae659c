#include "drivers/clock.h"

#include <chrono>
#include <thread>

namespace umbra::drivers {

double SystemClock::NowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void SystemClock::SleepFor(double seconds) {
  if (seconds > 0) std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
}

double ManualClock::NowSeconds() {
  std::lock_guard<std::mutex> lock(mutex_);
  return now_;
}

void ManualClock::Advance(double seconds) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (seconds > 0) now_ += seconds;
}

ScaledClock::ScaledClock(double factor) : factor_(factor), start_real_(real_.NowSeconds()) {}

double ScaledClock::NowSeconds() { return (real_.NowSeconds() - start_real_) * factor_; }

void ScaledClock::SleepFor(double seconds) { real_.SleepFor(seconds / factor_); }

std::shared_ptr<Clock> MakeSystemClock() { return std::make_shared<SystemClock>(); }

}  // namespace umbra::drivers
