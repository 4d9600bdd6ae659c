// Capability-keyed configuration: every backend describes its settings as data (key, type, unit, range,
// default), so `umbra devices` and the connection-string parser serve every backend with no per-driver code.
#pragma once

#include <map>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "core/status.h"

namespace umbra::drivers {

enum class SettingType { kBool, kInt, kDouble, kString, kChoice };
const char* SettingTypeName(SettingType type);

struct Capability {
  std::string key;  // as written in a connection string: `settle_ms`, `baud`
  SettingType type = SettingType::kDouble;
  std::string unit;  // "ms", "Hz", "deg", "" for none
  double min = 0.0;  // inclusive range for kInt / kDouble (ignored when min > max)
  double max = -1.0;
  std::string default_value;         // text form, parsed like a user value ("" = no default, optional)
  std::vector<std::string> choices;  // kChoice
  std::string description;
  bool has_range() const { return min <= max; }
};

// Capabilities as backends list them: IntSetting("baud", "Bd", 300, 4000000, "115200", "baud rate").
Capability IntSetting(const char* key, const char* unit, double min, double max, const char* default_value,
                      const char* description);
Capability RealSetting(const char* key, const char* unit, double min, double max, const char* default_value,
                       const char* description);
Capability TextSetting(const char* key, const char* default_value, const char* description);
Capability FlagSetting(const char* key, const char* default_value, const char* description);
Capability ChoiceSetting(const char* key, const char* default_value, std::vector<std::string> choices,
                         const char* description);

// Resolved settings: every capability of a backend with its value (defaults filled in). Values are kept as
// validated text and read typed.
class Settings {
 public:
  bool has(const std::string& key) const { return values_.count(key) != 0; }
  const std::string& text(const std::string& key) const;
  double number(const std::string& key) const;  // kInt, kDouble
  int integer(const std::string& key) const;
  bool flag(const std::string& key) const;
  void Set(const std::string& key, std::string value) { values_[key] = std::move(value); }
  const std::map<std::string, std::string>& values() const { return values_; }

 private:
  std::map<std::string, std::string> values_;
};

// Checks `given` (key -> text) against `capabilities` and fills in the defaults. `device` names the
// backend in messages: "serial:/dev/ttyUSB0: setting 'baud': expected an integer, got 'fast'".
Result<Settings> ResolveSettings(const std::string& device, const std::vector<Capability>& capabilities,
                                 const std::map<std::string, std::string>& given);

nlohmann::json CapabilityToJson(const Capability& capability);

}  // namespace umbra::drivers
