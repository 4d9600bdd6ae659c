// The `umbra` subcommands. Each lives in its own cmd_*.cpp: it declares its options on a CLI11
// subcommand and runs by calling the libraries. The table in main.cpp lists every command explicitly.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "core/status.h"

namespace umbra::tools {

// Flags every command has (DESIGN.md section 4).
struct CommonFlags {
  bool json = false;   // print the summary as JSON on stdout
  bool quiet = false;  // no progress output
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

// Prints `summary` as JSON (flags.json) or as "key: value" lines.
void PrintSummary(const nlohmann::json& summary, const CommonFlags& flags);

}  // namespace umbra::tools
