// Placeholder until the photon-stream issue builds it.
#include "tools/command.h"

#include <cstring>
#include <fstream>

namespace umbra::tools {
bool IsPtuFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  return in.gcount() == 8 && std::memcmp(magic, "PQTTTR\0\0", 8) == 0;
}
Result<nlohmann::json> DescribePtu(const std::string& path) { return UnimplementedError("PTU not yet built"); }
Result<Capture> PtuToCapture(const std::string& path, const std::string& plan_path) {
  return UnimplementedError("PTU not yet built");
}
}  // namespace umbra::tools
