// Progress on a terminal for long work: "label  123/456  27%  1.2e+03/s  ETA 0:12". Silent when stderr is
// not a terminal or when --quiet or --json was given.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "core/progress_callback.h"

namespace umbra::tools {

class Progress {
 public:
  Progress(std::string label, long total, bool quiet);
  ~Progress();
  // Reports `done` of `total` units; `extra` is appended (e.g. "count rate 1.2 Mcps").
  void Update(long done, const std::string& extra = "");
  void Finish();

 private:
  std::string label_;
  long total_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
};

// Draws a library's ProgressCallback (core/progress_callback.h): one line per stage, "label: stage ...".
class StageProgress {
 public:
  StageProgress(std::string label, bool quiet) : label_(std::move(label)), quiet_(quiet) {}
  // The callback to put into the library's options; valid while this object lives.
  ProgressCallback Callback();

 private:
  std::string label_;
  bool quiet_;
  std::string stage_;
  long total_ = -1;
  std::unique_ptr<Progress> current_;
};

}  // namespace umbra::tools
