// CLI11 validators for numeric options whose messages state the limit plainly (CLI11's own PositiveNumber and
// NonNegativeNumber print DBL_MAX with 300 digits).
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <string>

namespace umbra::tools {

// A finite number > 0.
inline CLI::Validator PositiveReal() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v) || !(v > 0))
          return "Value " + text + " is not a finite positive number";
        return "";
      },
      "POSITIVE");
}

// A finite number >= 0.
inline CLI::Validator NonNegativeReal() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v) || !(v >= 0))
          return "Value " + text + " is not a finite number >= 0";
        return "";
      },
      "NONNEGATIVE");
}

// An option whose text `parse` (text -> Result<T>) must accept: its error is a usage error (exit code 2).
template <typename Parse>
CLI::Validator ParsedBy(Parse parse, std::string name) {
  return CLI::Validator(
      [parse](std::string& text) -> std::string {
        const auto parsed = parse(text);
        return parsed.ok() ? "" : parsed.status().message();
      },
      std::move(name));
}

}  // namespace umbra::tools
