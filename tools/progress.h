// Progress on a terminal for long work: "label  123/456  27%  1.2e+03/s  ETA 0:12". Silent when stderr is
// not a terminal or when --quiet was given.
#pragma once

#include <chrono>
#include <string>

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

}  // namespace umbra::tools
