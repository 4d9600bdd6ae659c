// The first bytes of a file, for telling formats apart by their magic numbers.
#pragma once

#include <cstddef>
#include <string>

namespace umbra {

// Up to `bytes` bytes from the start of `path`; fewer when the file is shorter, "" when it cannot be read.
std::string ReadFileHead(const std::string& path, std::size_t bytes);

}  // namespace umbra
