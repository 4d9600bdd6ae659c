#include "core/json_io.h"
#include "core/file_paths.h"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/atomic_file.h"

namespace umbra {

Result<nlohmann::json> ReadJsonFile(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) return NotFoundError(path + ": file not found");
  if (fs::is_directory(path, ec)) return FormatError(path + ": is a folder, not a JSON file");
  UMBRA_RETURN_IF_ERROR(CheckRegularFile(path));
  std::ifstream in(path, std::ios::binary);
  if (!in) return IoError(path + ": cannot open");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) return FormatError(path + ": file is empty");
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    return FormatError(fmt::format("{}: not valid JSON at byte {}", path, e.byte));
  }
}

Status WriteJsonFile(const std::string& path, const nlohmann::json& j) {
  std::string text;
  try {
    text = j.dump(2) + "\n";
  } catch (const nlohmann::json::type_error& e) {
    return InvalidArgumentError(fmt::format("{}: cannot serialise JSON: {}", path, e.what()));
  }
  return WriteBytesAtomically(path, text);
}

}  // namespace umbra
