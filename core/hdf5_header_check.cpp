#include "core/internal/hdf5_header_check.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <optional>
#include <tuple>

#include <fmt/format.h>

#include "core/internal/hdf5_header_read.h"

extern char** environ;

namespace umbra::h5 {

namespace {

// The file last found sound, by identity: a reader opening the same unchanged file again (format detection,
// then the read) does not pay for a second child.
using FileIdentity = std::tuple<dev_t, ino_t, off_t, time_t, long>;
std::optional<FileIdentity> Identity(const std::string& path) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0) return std::nullopt;
  return FileIdentity{st.st_dev, st.st_ino, st.st_size, st.st_mtim.tv_sec, st.st_mtim.tv_nsec};
}
std::mutex g_mutex;
std::optional<FileIdentity> g_last_sound;

// Waits for `child` (started with the write end of the pipe whose read end is `pipe_read`: the end closes
// when the child exits, so poll bounds the wait) and turns how it ended into the check's status.
Status WaitForChild(pid_t child, int pipe_read, const std::string& path, int seconds) {
  pollfd pfd{pipe_read, POLLIN, 0};
  int ready = 0;
  while ((ready = poll(&pfd, 1, seconds * 1000)) < 0 && errno == EINTR) {
  }
  close(pipe_read);
  if (ready == 0) kill(child, SIGKILL);
  int status = 0;
  pid_t waited = 0;
  while ((waited = waitpid(child, &status, 0)) < 0 && errno == EINTR) {
  }
  if (waited < 0) return Status::Ok();  // SIGCHLD ignored by the host program: nothing to learn
  if (ready == 0)
    return FormatError(fmt::format(
        "{}: damaged HDF5 file (the HDF5 library did not finish reading its object headers in {} s)", path,
        seconds));
  if (WIFSIGNALED(status))
    return FormatError(
        fmt::format("{}: damaged HDF5 file (the HDF5 library crashed reading its object "
                    "headers: {})",
                    path, strsignal(WTERMSIG(status))));
  if (WEXITSTATUS(status) != 0)
    return FormatError(
        fmt::format("{}: damaged HDF5 file (the HDF5 library failed reading its object "
                    "headers, exit code {})",
                    path, WEXITSTATUS(status)));
  return Status::Ok();
}

}  // namespace

std::string CheckerPath() {
  for (const char* path : {UMBRA_HDF5_CHECKER_BUILT, UMBRA_HDF5_CHECKER_INSTALLED})
    if (access(path, X_OK) == 0) return path;
  return "";
}

std::size_t SmallPageResidentBytes() {
  // /proc/self/smaps_rollup: "Rss:" and "AnonHugePages:" in kB, one sum over all mappings.
  std::FILE* f = std::fopen("/proc/self/smaps_rollup", "r");
  if (!f) return 0;
  char line[256];
  unsigned long rss_kb = 0, huge_kb = 0, kb = 0;
  while (std::fgets(line, sizeof(line), f)) {
    if (std::sscanf(line, "Rss: %lu kB", &kb) == 1) rss_kb = kb;
    if (std::sscanf(line, "AnonHugePages: %lu kB", &kb) == 1) huge_kb = kb;
  }
  std::fclose(f);
  return rss_kb > huge_kb ? (rss_kb - huge_kb) * std::size_t{1024} : 0;
}

ChildStart ChildStartFor(std::size_t small_page_bytes) {
  static const std::string checker = CheckerPath();
  return small_page_bytes > kSpawnAboveSmallPageBytes && !checker.empty() ? ChildStart::kSpawned
                                                                          : ChildStart::kForked;
}

Status CheckHeadersInChild(const std::string& path, int seconds) {
  const std::optional<FileIdentity> identity = Identity(path);
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    if (identity && identity == g_last_sound) return Status::Ok();
  }
  UMBRA_RETURN_IF_ERROR(ChildStartFor(SmallPageResidentBytes()) == ChildStart::kSpawned
                            ? CheckInSpawnedChild(CheckerPath(), path, seconds)
                            : CheckInChild(path, seconds, ReadAllHeaders));
  std::lock_guard<std::mutex> lock(g_mutex);
  g_last_sound = identity;
  return Status::Ok();
}

Status CheckInSpawnedChild(const std::string& checker, const std::string& path, int seconds) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return Status::Ok();
  // The pipe's write end becomes the checker's stdout (it prints nothing there); stderr stays the
  // reader's, so a sanitizer's report of the checker is seen.
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  char* argv[] = {const_cast<char*>(checker.c_str()), const_cast<char*>(path.c_str()), nullptr};
  pid_t child = -1;
  const int spawned = posix_spawn(&child, checker.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (spawned != 0) {
    close(fds[0]);
    return Status::Ok();
  }
  return WaitForChild(child, fds[0], path, seconds);
}

Status CheckInChild(const std::string& path, int seconds, int (*work)(const std::string& path)) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return Status::Ok();
  const pid_t child = fork();
  if (child == 0) {
    close(fds[0]);
    _exit(work(path));  // no destructors, no atexit handlers: the parent's state is the parent's
  }
  close(fds[1]);
  if (child < 0) {
    close(fds[0]);
    return Status::Ok();
  }
  return WaitForChild(child, fds[0], path, seconds);
}

}  // namespace umbra::h5
