#include "core/file_paths.h"

#include <fmt/format.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace umbra {

namespace {

namespace fs = std::filesystem;

const char* KindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  return "not a regular file";
}

// The name with links, "." and ".." resolved as far as the path exists.
std::string Resolved(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  return ec ? fs::absolute(path).lexically_normal().string() : p.string();
}

bool SameFile(const std::string& a, const std::string& b) {
  if (Resolved(a) == Resolved(b)) return true;
  struct stat sa, sb;
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

}  // namespace

Status CheckRegularFile(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) return NotFoundError(path + ": file not found");
    return IoError(fmt::format("{}: cannot read: {}", path, std::strerror(errno)));
  }
  if (!S_ISREG(st.st_mode))
    return FormatError(fmt::format("{}: is {}, not a file", path, KindOf(st.st_mode)));
  return Status::Ok();
}

Status CheckOutputPaths(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs) {
  for (size_t i = 0; i < outputs.size(); ++i) {
    const NamedPath& out = outputs[i];
    if (out.path.empty()) continue;
    struct stat st;
    if (::stat(out.path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
      return InvalidArgumentError(
          fmt::format("{} '{}': is {}; refusing to write over it", out.role, out.path, KindOf(st.st_mode)));
    for (const NamedPath& in : inputs)
      if (!in.path.empty() && SameFile(out.path, in.path))
        return InvalidArgumentError(
            fmt::format("{} '{}' is the same file as {} '{}'; refusing to overwrite an input", out.role,
                        out.path, in.role, in.path));
    for (size_t k = 0; k < i; ++k)
      if (!outputs[k].path.empty() && SameFile(out.path, outputs[k].path))
        return InvalidArgumentError(
            fmt::format("{} '{}' and {} '{}' are the same file; give each output its own path",
                        outputs[k].role, outputs[k].path, out.role, out.path));
  }
  return Status::Ok();
}

std::string FileStem(const std::string& path) {
  std::filesystem::path p(path);
  if (p.filename().empty()) p = p.parent_path();
  return p.stem().string();
}

}  // namespace umbra
