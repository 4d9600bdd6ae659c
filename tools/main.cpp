// `umbra`: one executable, subcommands (docs/contracts.md). Exit codes: 0 success, 1 failure with one
// message naming the file and the problem, 2 bad usage.
#include <algorithm>
#include <cstdio>
#include <functional>
#include <new>
#include <string>
#include <vector>

#include "core/parallel_session.h"
#include "core/version.h"
#include "tools/cli_docs.h"
#include "tools/command.h"

namespace {

struct CommandEntry {
  const char* name;
  const char* description;
  std::function<std::unique_ptr<umbra::tools::Command>()> make;
};

// Every command, in the order `umbra --help` lists them.
const std::vector<CommandEntry>& Commands() {
  using namespace umbra::tools;
  static const std::vector<CommandEntry> kCommands = {
      {"info", "what a capture, PTU, mesh or reconstruction holds", MakeInfoCommand},
      {"convert", "any supported capture or PTU into the native HDF5", MakeConvertCommand},
      {"simulate", "render a capture of a hidden scene", MakeSimulateCommand},
      {"reconstruct", "reconstruct the hidden scene from a capture", MakeReconstructCommand},
      {"evaluate", "coverage and depth error against a ground-truth mesh", MakeEvaluateCommand},
      {"devices", "list devices found (sim always)", MakeDevicesCommand},
      {"acquire", "run a scan", MakeAcquireCommand},
      {"calibrate", "estimate a part of the sensor model from a calibration recording", MakeCalibrateCommand},
      {"diagnose", "locate the mismatch between a recording and its simulation, name the missing physics",
       MakeDiagnoseCommand},
      {"batch", "run many simulate / reconstruct / diagnose jobs (over MPI ranks under mpirun)",
       MakeBatchCommand},
  };
  return kCommands;
}

// The error as one line: "umbra CMD: message", or with --json {"error": ..., "command": ..., "exit_code":
// ...}.
int ReportError(bool json, const std::string& command, const std::string& message, int exit_code) {
  if (json)
    std::fprintf(
        stderr, "%s\n",
        nlohmann::json{{"error", message}, {"command", command}, {"exit_code", exit_code}}.dump().c_str());
  else
    std::fprintf(stderr, "umbra%s%s: %s\n", command.empty() ? "" : " ", command.c_str(), message.c_str());
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  umbra::ParallelSession parallel(&argc, &argv);  // MPI when started by mpirun / srun (docs/scaling.md)
  CLI::App app{"umbra: non-line-of-sight imaging (devices, acquisition, calibration, reconstruction)"};
  app.require_subcommand(1, 1);
  app.set_version_flag("--version", std::string("umbra ") + umbra::UmbraVersion());
  umbra::tools::CommonFlags flags;

  struct Active {
    CLI::App* sub;
    std::unique_ptr<umbra::tools::Command> command;
  };
  std::vector<Active> active;
  for (const CommandEntry& entry : Commands()) {
    CLI::App* sub = app.add_subcommand(entry.name, entry.description);
    sub->add_flag(
        "--json", flags.json,
        "the summary as one JSON object per line (per input file) on stdout; errors as JSON on stderr");
    sub->add_flag("-q,--quiet", flags.quiet, "nothing on stdout (unless --json) and no progress");
    auto command = entry.make();
    command->Setup(*sub);
    active.push_back({sub, std::move(command)});
  }

  // Hidden: the bash completion and the man page, generated from the options above (tools/cli_docs.h).
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args == std::vector<std::string>{"--completion", "bash"}) {
    std::printf("%s", umbra::tools::BashCompletion(app).c_str());
    return 0;
  }
  if (args == std::vector<std::string>{"--man"}) {
    std::printf("%s", umbra::tools::ManPage(app, umbra::UmbraVersion()).c_str());
    return 0;
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const bool json = std::find(args.begin(), args.end(), "--json") != args.end();
    if (e.get_exit_code() == 0 || !json) {
      const int code = app.exit(e);
      return code == 0 ? 0 : 2;
    }
    std::string command;
    for (CLI::App* sub : app.get_subcommands())
      if (sub->parsed()) command = sub->get_name();
    return ReportError(true, command, e.what(), 2);
  }

  for (Active& a : active) {
    if (!a.sub->parsed()) continue;
    umbra::Status status;
    try {
      status = a.command->Run(flags);
    } catch (const std::bad_alloc&) {
      // A last resort: readers bound what a file can make them allocate, options are range-checked.
      std::string args;
      for (int i = 2; i < argc; ++i) args += std::string(i > 2 ? " " : "") + argv[i];
      status =
          umbra::Status(umbra::StatusCode::kInternal, "out of memory (std::bad_alloc) working on: " + args);
    } catch (const std::exception& e) {
      status = umbra::InternalError(e.what());
    }
    if (!status.ok()) return ReportError(flags.json, a.sub->get_name(), status.message(), 1);
    return 0;
  }
  return 2;
}
