// Typed, optional fields of JSON objects (scan plans, sensor models): one reader per type, every error one
// FieldError naming the file and the field's dotted path, e.g.
// "sensor.json: field 'irf.sigma_ps': must be a number (got string)".
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/status.h"

namespace umbra {

// Each reader leaves *out as it is when `object` has no `key`. `parent` is the dotted path of `object` with a
// trailing dot ("" at the top level, "irf." inside "irf").
Status ReadNumber(const nlohmann::json& object, const char* key, const std::string& file,
                  const std::string& parent, double* out);
Status ReadNumberArray(const nlohmann::json& object, const char* key, const std::string& file,
                       const std::string& parent, std::vector<double>* out);
// An integer that fits an int (1.0 is not an integer).
Status ReadInteger(const nlohmann::json& object, const char* key, const std::string& file,
                   const std::string& parent, int* out);
// A non-negative integer.
Status ReadUnsigned(const nlohmann::json& object, const char* key, const std::string& file,
                    const std::string& parent, std::uint64_t* out);
Status ReadString(const nlohmann::json& object, const char* key, const std::string& file,
                  const std::string& parent, std::string* out);

}  // namespace umbra
