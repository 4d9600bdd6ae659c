// A simulated serial controller on a pseudo-terminal pair: the test's controller thread speaks a protocol
// on the master side while the driver opens the slave path through libserialport (the real serial path).
#pragma once

#include <atomic>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace umbra::drivers::testing {

class PtyDevice {
 public:
  // `handle(bytes)` receives what the driver wrote and returns what the controller answers ("" = nothing).
  explicit PtyDevice(std::function<std::string(const std::string&)> handle);
  ~PtyDevice();
  // The path to give libserialport (a link to the pty slave), and the pty itself.
  const std::string& slave_path() const { return slave_path_; }
  const std::string& pts_path() const { return pts_path_; }

 private:
  void Loop();
  int master_ = -1;
  std::string pts_path_;
  std::string link_dir_;
  std::string slave_path_;
  std::function<std::string(const std::string&)> handle_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace umbra::drivers::testing
