// The one overwrite policy of every command that writes (docs/contracts.md): an existing output is refused
// unless --force.
#include <filesystem>

#include "tools/command.h"

namespace umbra::tools {

void AddForceFlag(CLI::App& sub, bool* force) {
  sub.add_flag("--force", *force, "replace outputs that already exist (refused otherwise)");
}

Status CheckNotOverwriting(const std::vector<NamedPath>& outputs, bool force) {
  if (force) return Status::Ok();
  for (const NamedPath& out : outputs) {
    std::error_code ec;
    if (out.path.empty() || !std::filesystem::exists(out.path, ec)) continue;
    // An output folder that exists but is empty holds nothing to lose.
    if (std::filesystem::is_directory(out.path, ec) && std::filesystem::is_empty(out.path, ec)) continue;
    return InvalidArgumentError(out.path + " (" + out.role +
                                "): already exists; give --force to replace it, or another output");
  }
  return Status::Ok();
}

}  // namespace umbra::tools
