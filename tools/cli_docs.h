// The bash completion script and the man page of `umbra`, generated from the CLI's own definition (its
// CLI11 subcommands, options and help texts), so they list exactly what the program accepts:
// `umbra --completion bash`, `umbra --man` (the build writes both into build/share and installs them).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace umbra::tools {

std::string BashCompletion(const CLI::App& app);
// roff (man(7)) source of umbra(1).
std::string ManPage(const CLI::App& app, const std::string& version);

}  // namespace umbra::tools
