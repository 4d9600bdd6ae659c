// Command summaries: JSON (one object per line, full precision) or "label: value unit" lines rounded to five
// significant digits, the unit taken from the key's suffix (docs/contracts.md: keys carry their units).
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "core/communicator.h"
#include "tools/command.h"

namespace umbra::tools {

namespace {

// The key's unit suffix and its printed form; the longest match first ("_m2" before "_m").
const std::pair<const char*, const char*> kUnits[] = {{"_m2", " m²"},
                                                      {"_ps", " ps"},
                                                      {"_ns", " ns"},
                                                      {"_hz", " Hz"},
                                                      {"_deg", "°"},
                                                      {"_mw", " mW"},
                                                      {"_V", " V"},
                                                      {"_s", " s"},
                                                      {"_m", " m"},
                                                      {"seconds", " s"},
                                                      {"bytes_written", " bytes"}};

// The label ("bin width") and unit (" ps") of a key ("bin_width_ps").
std::pair<std::string, std::string> LabelAndUnit(const std::string& key) {
  std::string label = key, unit;
  for (const auto& [suffix, printed] : kUnits) {
    const std::string s = suffix;
    if (label.size() >= s.size() && label.compare(label.size() - s.size(), s.size(), s) == 0) {
      unit = printed;
      if (s[0] == '_') label.resize(label.size() - s.size());
      break;
    }
  }
  for (char& c : label)
    if (c == '_') c = ' ';
  return {label, unit};
}

std::string FormatScalar(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return "-";
  if (v.is_number_float()) {
    const double d = v.get<double>();
    // Whole numbers and large ones (times in ps, counts) without decimals; others to five digits.
    if (std::isfinite(d) && (d == std::round(d) || std::abs(d) >= 1e5) && std::abs(d) < 1e15)
      return fmt::format("{:.0f}", d);
    return fmt::format("{:.5g}", d);
  }
  return v.dump();
}

std::string FormatValue(const nlohmann::json& v) {
  if (!v.is_array()) return FormatScalar(v);
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + FormatValue(v[i]);
  return s + "]";
}

void PrintHuman(const nlohmann::json& value, const std::string& indent) {
  for (auto it = value.begin(); it != value.end(); ++it) {
    const auto [label, unit] = LabelAndUnit(it.key());
    if (it->is_object()) {
      std::printf("%s%s%s:\n", indent.c_str(), label.c_str(),
                  unit.empty() ? "" : (" (" + unit.substr(1) + ")").c_str());
      PrintHuman(*it, indent + "  ");
    } else if (it->is_array() && !it->empty() && (*it)[0].is_object()) {
      std::printf("%s%s:\n", indent.c_str(), label.c_str());
      for (const auto& item : *it) {
        std::printf("%s  -\n", indent.c_str());
        PrintHuman(item, indent + "    ");
      }
    } else {
      std::printf(
          "%s%s: %s%s\n", indent.c_str(), label.c_str(), FormatValue(*it).c_str(),
          it->is_number() || (it->is_array() && !it->empty() && (*it)[0].is_number()) ? unit.c_str() : "");
    }
  }
}

}  // namespace

void PrintSummary(const nlohmann::json& summary, const CommonFlags& flags) {
  if (!DefaultCommunicator().is_root()) return;  // ranks running one command together: rank 0 reports
  if (flags.json) {                              // asked for explicitly: printed even with --quiet
    std::printf("%s\n", summary.dump().c_str());
  } else if (!flags.quiet) {
    PrintHuman(summary, "");
  }
  std::fflush(stdout);
}

}  // namespace umbra::tools
