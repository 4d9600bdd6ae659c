// Placeholder until its issue builds it: the command exists so the table in main.cpp is complete.
#include "tools/command.h"

namespace umbra::tools {
namespace {
class EvaluateCommand : public Command {
 public:
  void Setup(CLI::App& sub) override { sub.allow_extras(); }
  Status Run(const CommonFlags&) override { return UnimplementedError("not yet built"); }
};
}  // namespace
std::unique_ptr<Command> MakeEvaluateCommand() { return std::make_unique<EvaluateCommand>(); }
}  // namespace umbra::tools
