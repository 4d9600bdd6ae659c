#include "tests/drivers/pty_device.h"

#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cstdarg>
#include <filesystem>
#include <stdexcept>

// Linux pseudo-terminals have no modem-control lines: TIOCMGET / TIOCMSET / TIOCMBIS / TIOCMBIC fail with
// ENOTTY there, and libserialport's sp_open reads them. This test binary answers those four requests for
// pty slaves (lines idle) and passes every other ioctl to the C library, so the rest of libserialport's
// real open / termios / read / write path runs unchanged.
extern "C" int ioctl(int fd, unsigned long request, ...) {
  va_list args;
  va_start(args, request);
  void* arg = va_arg(args, void*);
  va_end(args);
  using IoctlFn = int (*)(int, unsigned long, ...);
  static IoctlFn real = reinterpret_cast<IoctlFn>(dlsym(RTLD_NEXT, "ioctl"));
  const int rc = real(fd, request, arg);
  const bool modem = request == TIOCMGET || request == TIOCMSET || request == TIOCMBIS || request == TIOCMBIC;
  if (rc < 0 && modem && (errno == ENOTTY || errno == EINVAL)) {
    char name[64];
    if (::ttyname_r(fd, name, sizeof name) == 0 && std::string(name).rfind("/dev/pts/", 0) == 0) {
      if (request == TIOCMGET) *static_cast<int*>(arg) = TIOCM_DSR | TIOCM_CTS;
      return 0;
    }
  }
  return rc;
}

namespace umbra::drivers::testing {

PtyDevice::PtyDevice(std::function<std::string(const std::string&)> handle) : handle_(std::move(handle)) {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0)
    throw std::runtime_error("cannot create a pseudo-terminal pair");
  pts_path_ = ::ptsname(master_);
  // libserialport accepts only "/dev/NAME" with a /sys/class/tty/NAME entry; a symlink reached through
  // "/dev/../../../" names the same file from both roots, so the pty passes its port-metadata lookup.
  link_dir_ = std::filesystem::temp_directory_path() /
              ("umbra-pty-" + std::to_string(::getpid()) + "-" + std::to_string(master_));
  std::filesystem::create_directories(link_dir_);
  std::filesystem::remove(link_dir_ + "/tty");
  std::filesystem::create_symlink(pts_path_, link_dir_ + "/tty");
  slave_path_ = "/dev/../../.." + link_dir_ + "/tty";
  // Raw mode on the slave so nothing is echoed or translated before the driver configures it.
  const int slave = ::open(pts_path_.c_str(), O_RDWR | O_NOCTTY);
  if (slave >= 0) {
    termios t{};
    ::tcgetattr(slave, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(slave, TCSANOW, &t);
    ::close(slave);
  }
  thread_ = std::thread([this] { Loop(); });
}

PtyDevice::~PtyDevice() {
  stop_ = true;
  thread_.join();
  ::close(master_);
  std::error_code ec;
  std::filesystem::remove_all(link_dir_, ec);
}

void PtyDevice::Loop() {
  char buffer[512];
  while (!stop_) {
    pollfd p{master_, POLLIN, 0};
    const int ready = ::poll(&p, 1, 5);
    if (ready <= 0) continue;
    if (!(p.revents & POLLIN)) {  // POLLHUP while no slave is open
      ::usleep(1000);
      continue;
    }
    const ssize_t n = ::read(master_, buffer, sizeof buffer);
    if (n <= 0) continue;  // EIO while no slave is open
    const std::string reply = handle_(std::string(buffer, size_t(n)));
    size_t done = 0;
    while (done < reply.size()) {
      const ssize_t w = ::write(master_, reply.data() + done, reply.size() - done);
      if (w <= 0) break;
      done += size_t(w);
    }
  }
}

}  // namespace umbra::drivers::testing
