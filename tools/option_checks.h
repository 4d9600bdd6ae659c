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

}  // namespace umbra::tools
