#include <cstdio>
#include <string>

#include "core/communicator.h"
#include "tools/command.h"

namespace umbra::tools {

namespace {
void PrintHuman(const nlohmann::json& value, const std::string& indent) {
  for (auto it = value.begin(); it != value.end(); ++it) {
    if (it->is_object()) {
      std::printf("%s%s:\n", indent.c_str(), it.key().c_str());
      PrintHuman(*it, indent + "  ");
    } else {
      const std::string text = it->is_string() ? it->get<std::string>() : it->dump();
      std::printf("%s%s: %s\n", indent.c_str(), it.key().c_str(), text.c_str());
    }
  }
}
}  // namespace

void PrintSummary(const nlohmann::json& summary, const CommonFlags& flags) {
  if (!DefaultCommunicator().is_root()) return;  // ranks running one command together: rank 0 reports
  if (flags.json) {
    std::printf("%s\n", summary.dump(2).c_str());
  } else {
    PrintHuman(summary, "");
  }
  std::fflush(stdout);
}

}  // namespace umbra::tools
