#include "acquisition/internal/file_byte_source.h"
#include "core/file_paths.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>
#include <cerrno>
#include <cstring>

namespace umbra::acquisition {

Status FileByteSource::Read(std::uint64_t offset, size_t n, void* out) const {
  auto* p = static_cast<char*>(out);
  while (n > 0) {
    const ssize_t got = ::pread(fd_, p, n, static_cast<off_t>(offset));
    if (got < 0 && errno == EINTR) continue;
    if (got < 0)
      return IoError(fmt::format("{}: byte {}: read failed: {}", path_, offset, std::strerror(errno)));
    if (got == 0) return FormatError(fmt::format("{}: byte {}: unexpected end of file", path_, offset));
    p += got;
    n -= static_cast<size_t>(got);
    offset += static_cast<std::uint64_t>(got);
  }
  return Status::Ok();
}

Result<std::pair<int, std::uint64_t>> OpenForReading(const std::string& path) {
  // Opening a FIFO would block until a writer appears.
  UMBRA_RETURN_IF_ERROR(CheckRegularFile(path));
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return NotFoundError(fmt::format("{}: no such file", path));
    return IoError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return IoError(fmt::format("{}: not a regular file", path));
  }
  return std::make_pair(fd, static_cast<std::uint64_t>(st.st_size));
}

}  // namespace umbra::acquisition
