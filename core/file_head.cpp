#include "core/file_head.h"
#include "core/file_paths.h"

#include <algorithm>
#include <fstream>

namespace umbra {

std::string ReadFileHead(const std::string& path, std::size_t bytes) {
  if (!CheckRegularFile(path).ok()) return "";  // a FIFO or device would block
  std::ifstream in(path, std::ios::binary);
  std::string head(bytes, '\0');
  in.read(head.data(), static_cast<std::streamsize>(bytes));
  head.resize(static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount())));
  return head;
}

}  // namespace umbra
