// A hook through which long library work (a reconstruction, a path-traced render, a fit) reports how far it
// is; the CLI draws it on a terminal (tools/progress.h). Empty by default: the work runs silently.
#pragma once

#include <atomic>
#include <functional>
#include <mutex>
#include <string>

namespace umbra {

// `done` of `total` units of the named stage. Called one call at a time, possibly from a worker thread.
using ProgressCallback = std::function<void(const std::string& stage, long done, long total)>;

// Counts units finished by the threads of a parallel loop and passes the count on; a thread that finds the
// callback busy skips the report (the next one carries the count), so the loop never waits on it.
class ProgressCounter {
 public:
  ProgressCounter(const ProgressCallback& callback, std::string stage, long total)
      : callback_(callback), stage_(std::move(stage)), total_(total) {
    Report(0);
  }
  ProgressCounter(const ProgressCounter&) = delete;
  ProgressCounter& operator=(const ProgressCounter&) = delete;

  void Add(long units = 1) {
    if (!callback_) return;
    Report(done_.fetch_add(units, std::memory_order_relaxed) + units);
  }

 private:
  void Report(long done) {
    if (!callback_) return;
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (lock.owns_lock() || done == total_) {
      if (!lock.owns_lock()) lock.lock();  // the last unit is always reported
      callback_(stage_, done, total_);
    }
  }

  const ProgressCallback& callback_;
  const std::string stage_;
  const long total_;
  std::atomic<long> done_{0};
  std::mutex mutex_;
};

}  // namespace umbra
