// The job list of `umbra batch --jobs FILE` (docs/scaling.md): one job per line, the arguments of one
// `umbra` command without the word `umbra` ("reconstruct --method fk --in a.h5 --out a_fk"), split at
// white space; "double quotes" keep spaces in an argument; `#` starts a comment; blank lines are skipped.
// Every job names its output with --out (skipping finished jobs and the atomic writes rely on it), and no
// two jobs write the same output.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"

namespace umbra::tools {

struct BatchJob {
  int line = 0;                   // in the manifest, from 1
  std::vector<std::string> args;  // args[0] is the command
  std::string out;                // the value of --out
  std::string key;                // stable hash of the arguments (names the job's finished marker)
};

// The commands a job may run.
bool IsBatchCommand(const std::string& name);

// Splits one manifest line into arguments; an unterminated quote is an error.
Result<std::vector<std::string>> SplitJobLine(const std::string& line);

// Reads and checks the manifest; errors name the file and the line.
Result<std::vector<BatchJob>> ReadBatchManifest(const std::string& path);

}  // namespace umbra::tools
