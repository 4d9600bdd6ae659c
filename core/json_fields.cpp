#include "core/json_fields.h"

#include <limits>

namespace umbra {

namespace {

Status Wrong(const nlohmann::json& value, const std::string& file, const std::string& field,
             const char* expected) {
  return FieldError(file, field, std::string("must be ") + expected + " (got " + value.type_name() + ")");
}

// A scalar field of the JSON type `is` accepts, read as T.
template <typename T>
Status ReadScalar(const nlohmann::json& object, const char* key, const std::string& file,
                  const std::string& parent, bool (nlohmann::json::*is)() const noexcept,
                  const char* expected, T* out) {
  if (!object.contains(key)) return Status::Ok();
  const nlohmann::json& v = object.at(key);
  if (!(v.*is)()) return Wrong(v, file, parent + key, expected);
  *out = v.get<T>();
  return Status::Ok();
}

}  // namespace

Status ReadNumber(const nlohmann::json& object, const char* key, const std::string& file,
                  const std::string& parent, double* out) {
  return ReadScalar(object, key, file, parent, &nlohmann::json::is_number, "a number", out);
}

Status ReadNumberArray(const nlohmann::json& object, const char* key, const std::string& file,
                       const std::string& parent, std::vector<double>* out) {
  if (!object.contains(key)) return Status::Ok();
  const nlohmann::json& v = object.at(key);
  if (!v.is_array()) return Wrong(v, file, parent + key, "an array of numbers");
  std::vector<double> values;
  values.reserve(v.size());
  for (const nlohmann::json& e : v) {
    if (!e.is_number()) return Wrong(e, file, parent + key, "an array of numbers");
    values.push_back(e.get<double>());
  }
  *out = std::move(values);
  return Status::Ok();
}

Status ReadInteger(const nlohmann::json& object, const char* key, const std::string& file,
                   const std::string& parent, int* out) {
  if (!object.contains(key)) return Status::Ok();
  const nlohmann::json& v = object.at(key);
  if (!v.is_number_integer()) return Wrong(v, file, parent + key, "an integer");
  if (v.is_number_unsigned() ? v.get<std::uint64_t>() > std::uint64_t(std::numeric_limits<int>::max())
                             : v.get<std::int64_t>() < std::numeric_limits<int>::min() ||
                                   v.get<std::int64_t>() > std::numeric_limits<int>::max())
    return FieldError(file, parent + key, "integer " + v.dump() + " is out of range");
  *out = v.get<int>();
  return Status::Ok();
}

Status ReadUnsigned(const nlohmann::json& object, const char* key, const std::string& file,
                    const std::string& parent, std::uint64_t* out) {
  return ReadScalar(object, key, file, parent, &nlohmann::json::is_number_unsigned, "a non-negative integer",
                    out);
}

Status ReadString(const nlohmann::json& object, const char* key, const std::string& file,
                  const std::string& parent, std::string* out) {
  return ReadScalar(object, key, file, parent, &nlohmann::json::is_string, "a string", out);
}

}  // namespace umbra
