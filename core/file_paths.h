// Checks on the paths a command reads and writes (DESIGN.md section 5): readers refuse anything but a
// regular file (a FIFO or a device would block or never end), and no output may be one of the command's
// inputs (by name or by inode), a device, or another of its outputs. One helper, used by every command.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"

namespace umbra {

// NotFound when `path` does not exist; FormatError naming the kind when it is a folder, FIFO, socket or
// device. Symbolic links are followed.
Status CheckRegularFile(const std::string& path);

// A path a command uses, with what names it on the command line ("--out", "input", "report.json in --out").
struct NamedPath {
  std::string path;
  std::string role;
};

// InvalidArgument when an output is an input (the same name after resolving links and "..", or the same
// file by device and inode), when two outputs are the same file, or when an output exists and is not a
// regular file (a folder, device, FIFO or socket). Empty paths are ignored.
Status CheckOutputPaths(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs);

// What a figure's title calls a file or folder: its stem ("data/exit_sign.mat" -> "exit_sign"; a folder's
// name, trailing slashes ignored).
std::string FileStem(const std::string& path);

}  // namespace umbra
