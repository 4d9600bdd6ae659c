// A ByteSource over an open file descriptor (pread), for parsing headers without reading whole files.
#pragma once

#include <string>

#include "acquisition/ptu_header.h"

namespace umbra::acquisition {

class FileByteSource : public ByteSource {
 public:
  // Does not take ownership of `fd`.
  FileByteSource(int fd, std::uint64_t size, std::string path)
      : fd_(fd), size_(size), path_(std::move(path)) {}
  std::uint64_t size() const override { return size_; }
  Status Read(std::uint64_t offset, size_t n, void* out) const override;

 private:
  int fd_;
  std::uint64_t size_;
  std::string path_;
};

// Opens `path` for reading; returns the descriptor and the file size.
Result<std::pair<int, std::uint64_t>> OpenForReading(const std::string& path);

}  // namespace umbra::acquisition
