#include "tools/progress.h"

#include <unistd.h>

#include <cstdio>
#include <memory>

namespace umbra::tools {

Progress::Progress(std::string label, long total, bool quiet)
    : label_(std::move(label)), total_(total), enabled_(!quiet && ::isatty(STDERR_FILENO)) {
  start_ = last_print_ = std::chrono::steady_clock::now();
}

Progress::~Progress() { Finish(); }

void Progress::Update(long done, const std::string& extra) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (done < total_ && now - last_print_ < std::chrono::milliseconds(100)) return;
  last_print_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const long eta = rate > 0 ? static_cast<long>((total_ - done) / rate) : 0;
  std::fprintf(stderr, "\r%s  %ld/%ld  %3.0f%%  %.3g/s  ETA %ld:%02ld  %s\x1b[K", label_.c_str(), done,
               total_, total_ > 0 ? 100.0 * done / total_ : 100.0, rate, eta / 60, eta % 60, extra.c_str());
}

void Progress::Finish() {
  if (!enabled_ || finished_) return;
  finished_ = true;
  std::fprintf(stderr, "\n");
}

}  // namespace umbra::tools

namespace umbra::tools {

ProgressCallback StageProgress::Callback() {
  if (quiet_) return {};
  return [this](const std::string& stage, long done, long total) {
    if (!current_ || stage != stage_ || total != total_) {
      current_.reset();  // finishes the previous stage's line
      stage_ = stage;
      total_ = total;
      current_ = std::make_unique<Progress>(label_ + ": " + stage, total, quiet_);
    }
    current_->Update(done);
  };
}

}  // namespace umbra::tools
