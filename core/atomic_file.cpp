#include "core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace umbra {

namespace {

Status FsyncPath(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return IoError(path + ": cannot open for fsync: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) return IoError(path + ": fsync failed: " + std::strerror(errno));
  return Status::Ok();
}

}  // namespace

Status WriteFileAtomically(const std::string& path, const std::function<Status(const std::string&)>& write) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    return NotFoundError(path + ": folder '" + dir.string() + "' does not exist");
  // The rename would replace a device node, FIFO or folder link with a file.
  if (fs::exists(target, ec) && !fs::is_regular_file(target, ec))
    return InvalidArgumentError(path + ": exists and is not a regular file; refusing to replace it");
  const std::string tmp =
      (dir / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()))).string();
  Status s = write(tmp);
  if (s.ok()) s = FsyncPath(tmp);
  if (s.ok() && std::rename(tmp.c_str(), path.c_str()) != 0)
    s = IoError(path + ": cannot rename temporary file: " + std::strerror(errno));
  if (!s.ok()) {
    fs::remove(tmp, ec);
    // The message names the real target, not the temporary.
    std::string m = s.message();
    for (size_t at = m.find(tmp); at != std::string::npos; at = m.find(tmp, at + path.size()))
      m.replace(at, tmp.size(), path);
    return Status(s.code(), m);
  }
  return FsyncPath(dir.string());
}

Status WriteBytesAtomically(const std::string& path, const std::string& bytes) {
  return WriteFileAtomically(path, [&](const std::string& tmp) -> Status {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return IoError(path + ": cannot create file");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) return IoError(path + ": write failed");
    return Status::Ok();
  });
}

}  // namespace umbra
