#include "core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/communicator.h"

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
  if (!DefaultCommunicator().is_root()) return Status::Ok();  // ranks run one command: rank 0 writes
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

Status WriteFolderAtomically(const std::string& dir, const std::function<Status(const std::string&)>& write) {
  if (!DefaultCommunicator().is_root()) return Status::Ok();
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path target = fs::absolute(dir, ec);
  if (fs::exists(target, ec) && !fs::is_directory(target, ec))
    return InvalidArgumentError(fmt::format("{}: exists and is not a folder", dir));
  const fs::path parent = target.parent_path();
  // The topmost folder this call creates, removed again on failure so nothing is left behind.
  fs::path created;
  for (fs::path p = target; !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
    created = p;
    if (p == p.parent_path()) break;
  }
  auto fail = [&](Status s) {
    std::error_code ignored;
    if (!created.empty()) fs::remove_all(created, ignored);
    return s;
  };
  if (!parent.empty() && !fs::exists(parent, ec)) fs::create_directories(parent, ec);
  if (ec) return fail(IoError(fmt::format("{}: cannot create the parent folder: {}", dir, ec.message())));
  const fs::path staging = parent / fmt::format(".{}.staging-{}", target.filename().string(), ::getpid());
  fs::remove_all(staging, ec);
  if (!fs::create_directory(staging, ec) || ec)
    return fail(
        IoError(fmt::format("{}: cannot create the staging folder: {}", staging.string(), ec.message())));
  Status st = write(staging.string());
  if (st.ok()) {
    fs::create_directories(target, ec);
    if (ec) st = IoError(fmt::format("{}: cannot create the folder: {}", dir, ec.message()));
  }
  if (st.ok()) {
    for (const auto& entry : fs::directory_iterator(staging)) {
      fs::rename(entry.path(), target / entry.path().filename(), ec);
      if (ec) {
        st = IoError(
            fmt::format("{}: cannot move {} in: {}", dir, entry.path().filename().string(), ec.message()));
        break;
      }
    }
  }
  fs::remove_all(staging, ec);
  return st.ok() ? st : fail(st);
}

}  // namespace umbra
