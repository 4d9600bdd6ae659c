#include "core/internal/hdf5_header_check.h"

#include <fcntl.h>
#include <hdf5.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <mutex>
#include <optional>
#include <tuple>

#include <fmt/format.h>

namespace umbra::h5 {

namespace {

herr_t ReadAttributeHeader(hid_t object, const char* name, const H5A_info_t*, void*) {
  const hid_t a = H5Aopen(object, name, H5P_DEFAULT);
  if (a < 0) return 0;
  const hid_t type = H5Aget_type(a), space = H5Aget_space(a);
  if (type >= 0) H5Tclose(type);
  if (space >= 0) H5Sclose(space);
  H5Aclose(a);
  return 0;
}

herr_t ReadObjectHeader(hid_t location, const char* name, const H5O_info_t* info, void*) {
  const hid_t object = H5Oopen(location, name, H5P_DEFAULT);
  if (object < 0) return 0;
  if (info->type == H5O_TYPE_DATASET) {
    const hid_t type = H5Dget_type(object), space = H5Dget_space(object), plist = H5Dget_create_plist(object);
    if (type >= 0) H5Tclose(type);
    if (space >= 0) H5Sclose(space);
    if (plist >= 0) {
      H5Pget_layout(plist);
      H5Pget_nfilters(plist);
      H5Pclose(plist);
    }
  }
  hsize_t at = 0;
  H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_NATIVE, &at, ReadAttributeHeader, nullptr);
  H5Oclose(object);
  return 0;
}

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

int ReadHeaders(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f >= 0) H5Ovisit(f, H5_INDEX_NAME, H5_ITER_NATIVE, ReadObjectHeader, nullptr);
  return 0;  // a file the library refuses cleanly is the reader's to report
}

}  // namespace

Status CheckHeadersInChild(const std::string& path, int seconds) {
  const std::optional<FileIdentity> identity = Identity(path);
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    if (identity && identity == g_last_sound) return Status::Ok();
  }
  UMBRA_RETURN_IF_ERROR(CheckInChild(path, seconds, ReadHeaders));
  std::lock_guard<std::mutex> lock(g_mutex);
  g_last_sound = identity;
  return Status::Ok();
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
  // The child's end of the pipe closes when it exits; poll bounds the wait.
  pollfd pfd{fds[0], POLLIN, 0};
  int ready = 0;
  while ((ready = poll(&pfd, 1, seconds * 1000)) < 0 && errno == EINTR) {
  }
  close(fds[0]);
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

}  // namespace umbra::h5
