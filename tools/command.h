// The `umbra` subcommands. Each lives in its own cmd_*.cpp: it declares its options on a CLI11
// subcommand and runs by calling the libraries. The table in main.cpp lists every command explicitly.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/file_paths.h"
#include "core/status.h"

namespace umbra::tools {

// Flags every command has (docs/contracts.md).
struct CommonFlags {
  bool json = false;   // the summary as one JSON object per line on stdout (per input file); errors as JSON
  bool quiet = false;  // nothing on stdout (unless --json) and no progress
  // Progress on stderr is drawn only without --quiet and --json (and only on a terminal).
  bool progress_silenced() const { return quiet || json; }
};

class Command {
 public:
  virtual ~Command() = default;
  // Declares the command's options on its subcommand.
  virtual void Setup(CLI::App& sub) = 0;
  // Runs the command after parsing; a non-OK status becomes "umbra: <message>" and exit code 1.
  virtual Status Run(const CommonFlags& flags) = 0;
};

std::unique_ptr<Command> MakeInfoCommand();         // cmd_info.cpp
std::unique_ptr<Command> MakeConvertCommand();      // cmd_convert.cpp
std::unique_ptr<Command> MakeSimulateCommand();     // cmd_simulate.cpp
std::unique_ptr<Command> MakeReconstructCommand();  // cmd_reconstruct.cpp
std::unique_ptr<Command> MakeEvaluateCommand();     // cmd_evaluate.cpp
std::unique_ptr<Command> MakeDevicesCommand();      // cmd_devices.cpp
std::unique_ptr<Command> MakeAcquireCommand();      // cmd_acquire.cpp
std::unique_ptr<Command> MakeCalibrateCommand();    // cmd_calibrate.cpp
std::unique_ptr<Command> MakeDiagnoseCommand();     // cmd_diagnose.cpp
std::unique_ptr<Command> MakeBatchCommand();        // cmd_batch.cpp

// Prints `summary` as one line of JSON (flags.json, full precision) or as "label: value unit" lines rounded
// for reading; nothing with --quiet alone.
void PrintSummary(const nlohmann::json& summary, const CommonFlags& flags);

// The one overwrite policy (docs/contracts.md): every command that writes refuses an output that already
// exists unless --force. Adds the --force flag to `sub`.
void AddForceFlag(CLI::App& sub, bool* force);
// InvalidArgument naming the option and the file when one of `outputs` exists and `force` is false; empty
// paths are ignored.
Status CheckNotOverwriting(const std::vector<NamedPath>& outputs, bool force);

}  // namespace umbra::tools
