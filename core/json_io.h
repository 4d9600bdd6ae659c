// JSON files (scan plans, sensor models, reports).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/status.h"

namespace umbra {

// Errors name the file and, for a parse error, the byte offset.
Result<nlohmann::json> ReadJsonFile(const std::string& path);
// Pretty-printed (indent 2) with a trailing newline; atomic.
Status WriteJsonFile(const std::string& path, const nlohmann::json& j);

}  // namespace umbra
