#include "tools/command.h"

namespace umbra::tools {
namespace {
class InfoCommand : public Command {
 public:
  void Setup(CLI::App& sub) override { sub.add_option("files", files_)->required(); }
  Status Run(const CommonFlags&) override { return UnimplementedError("not yet built"); }

 private:
  std::vector<std::string> files_;
};
}  // namespace
std::unique_ptr<Command> MakeInfoCommand() { return std::make_unique<InfoCommand>(); }
}  // namespace umbra::tools
