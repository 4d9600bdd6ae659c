#include "drivers/capability.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>

namespace umbra::drivers {

Capability IntSetting(const char* key, const char* unit, double min, double max, const char* default_value,
                      const char* description) {
  return {key, SettingType::kInt, unit, min, max, default_value, {}, description};
}

Capability RealSetting(const char* key, const char* unit, double min, double max, const char* default_value,
                       const char* description) {
  return {key, SettingType::kDouble, unit, min, max, default_value, {}, description};
}

Capability TextSetting(const char* key, const char* default_value, const char* description) {
  return {key, SettingType::kString, "", 0, -1, default_value, {}, description};
}

Capability FlagSetting(const char* key, const char* default_value, const char* description) {
  return {key, SettingType::kBool, "", 0, -1, default_value, {}, description};
}

Capability ChoiceSetting(const char* key, const char* default_value, std::vector<std::string> choices,
                         const char* description) {
  return {key, SettingType::kChoice, "", 0, -1, default_value, std::move(choices), description};
}

const char* SettingTypeName(SettingType type) {
  switch (type) {
    case SettingType::kBool:
      return "bool";
    case SettingType::kInt:
      return "int";
    case SettingType::kDouble:
      return "double";
    case SettingType::kString:
      return "string";
    case SettingType::kChoice:
      return "choice";
  }
  return "?";
}

namespace {

bool ParseDouble(const std::string& text, double* value) {
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, *value);
  return ec == std::errc() && ptr == end && std::isfinite(*value);
}

bool ParseLong(const std::string& text, long long* value) {
  if (text.empty()) return false;
  int base = 10;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    base = 16;
    begin += 2;
  }
  auto [ptr, ec] = std::from_chars(begin, end, *value, base);
  return ec == std::errc() && ptr == end;
}

bool ParseBool(const std::string& text, bool* value) {
  if (text == "1" || text == "true" || text == "on" || text == "yes") return *value = true, true;
  if (text == "0" || text == "false" || text == "off" || text == "no") return *value = false, true;
  return false;
}

std::string RangeText(const Capability& c) {
  return fmt::format("[{}, {}]{}", c.min, c.max, c.unit.empty() ? "" : " " + c.unit);
}

// Checks one value; returns the canonical text.
Result<std::string> CheckValue(const std::string& device, const Capability& c, const std::string& value) {
  auto bad = [&](const std::string& problem) {
    return InvalidArgumentError(fmt::format("{}: setting '{}': {}", device, c.key, problem));
  };
  switch (c.type) {
    case SettingType::kBool: {
      bool b = false;
      if (!ParseBool(value, &b)) return bad(fmt::format("expected true or false, got '{}'", value));
      return std::string(b ? "true" : "false");
    }
    case SettingType::kInt: {
      long long v = 0;
      if (!ParseLong(value, &v)) return bad(fmt::format("expected an integer, got '{}'", value));
      if (c.has_range() && (v < c.min || v > c.max))
        return bad(fmt::format("{} is outside {}", value, RangeText(c)));
      return std::to_string(v);
    }
    case SettingType::kDouble: {
      double v = 0;
      if (!ParseDouble(value, &v)) return bad(fmt::format("expected a number, got '{}'", value));
      if (c.has_range() && (v < c.min || v > c.max))
        return bad(fmt::format("{} is outside {}", value, RangeText(c)));
      return value;
    }
    case SettingType::kString:
      return value;
    case SettingType::kChoice:
      for (const std::string& choice : c.choices)
        if (choice == value) return value;
      return bad(fmt::format("'{}' is not one of {}", value, fmt::join(c.choices, ", ")));
  }
  return value;
}

}  // namespace

const std::string& Settings::text(const std::string& key) const {
  static const std::string kEmpty;
  auto it = values_.find(key);
  return it == values_.end() ? kEmpty : it->second;
}

double Settings::number(const std::string& key) const {
  double v = 0;
  if (!ParseDouble(text(key), &v)) {
    long long l = 0;
    if (ParseLong(text(key), &l)) return static_cast<double>(l);
    return 0.0;
  }
  return v;
}

int Settings::integer(const std::string& key) const {
  long long v = 0;
  if (ParseLong(text(key), &v)) return static_cast<int>(v);
  return static_cast<int>(number(key));
}

bool Settings::flag(const std::string& key) const { return text(key) == "true"; }

Result<Settings> ResolveSettings(const std::string& device, const std::vector<Capability>& capabilities,
                                 const std::map<std::string, std::string>& given) {
  Settings settings;
  for (const auto& [key, value] : given) {
    const Capability* found = nullptr;
    for (const Capability& c : capabilities)
      if (c.key == key) found = &c;
    if (!found) {
      std::vector<std::string> keys;
      for (const Capability& c : capabilities) keys.push_back(c.key);
      return InvalidArgumentError(
          fmt::format("{}: unknown setting '{}' (known: {})", device, key,
                      keys.empty() ? "none" : fmt::format("{}", fmt::join(keys, ", "))));
    }
    UMBRA_ASSIGN_OR_RETURN(std::string canonical, CheckValue(device, *found, value));
    settings.Set(key, canonical);
  }
  for (const Capability& c : capabilities) {
    if (settings.has(c.key) || c.default_value.empty()) continue;
    UMBRA_ASSIGN_OR_RETURN(std::string canonical, CheckValue(device, c, c.default_value));
    settings.Set(c.key, canonical);
  }
  return settings;
}

nlohmann::json CapabilityToJson(const Capability& c) {
  nlohmann::json j = {{"key", c.key}, {"type", SettingTypeName(c.type)}, {"description", c.description}};
  if (!c.unit.empty()) j["unit"] = c.unit;
  if (c.has_range()) j["range"] = {c.min, c.max};
  if (!c.default_value.empty()) j["default"] = c.default_value;
  if (!c.choices.empty()) j["choices"] = c.choices;
  return j;
}

}  // namespace umbra::drivers
