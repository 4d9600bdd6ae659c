// The injected clock of device timing (DESIGN.md section 5): drivers wait and time-stamp through a Clock
// so that tests and `speed=max` simulations run on a manual clock, exactly and fast.
#pragma once

#include <memory>
#include <mutex>

namespace umbra::drivers {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual double NowSeconds() = 0;            // monotonic
  virtual void SleepFor(double seconds) = 0;  // returns after `seconds` of this clock's time
};

// std::chrono::steady_clock and real sleeps.
class SystemClock : public Clock {
 public:
  double NowSeconds() override;
  void SleepFor(double seconds) override;
};

// Time moves only when someone sleeps or advances it. Thread-safe.
class ManualClock : public Clock {
 public:
  explicit ManualClock(double start_seconds = 0.0) : now_(start_seconds) {}
  double NowSeconds() override;
  void SleepFor(double seconds) override { Advance(seconds); }
  void Advance(double seconds);

 private:
  std::mutex mutex_;
  double now_;
};

// Device time running `factor` times faster than real time (a simulation at speed=FACTOR).
class ScaledClock : public Clock {
 public:
  explicit ScaledClock(double factor);
  double NowSeconds() override;
  void SleepFor(double seconds) override;

 private:
  double factor_;
  SystemClock real_;
  double start_real_;
};

std::shared_ptr<Clock> MakeSystemClock();

}  // namespace umbra::drivers
