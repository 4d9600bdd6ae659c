// Helpers shared by the test binaries: the real-data folder, temporary folders, running the `umbra` binary.
#pragma once

#include <gtest/gtest.h>

#include <initializer_list>
#include <string>
#include <vector>

namespace umbra::testing {

// ../shared/data (from UMBRA_SHARED_DATA), or "" when it is absent.
std::string SharedDataDir();
// Path of a file under the shared data folder.
std::string SharedDataPath(const std::string& relative);

// Skips the current test, naming the missing file, when a shared recording is absent.
#define UMBRA_REQUIRE_SHARED_DATA(relative)                                                          \
  do {                                                                                               \
    if (::umbra::testing::SharedDataPath(relative).empty())                                          \
      GTEST_SKIP() << "shared recording '" << (relative) << "' not found (set UMBRA_SHARED_DATA to " \
                   << "the shared/data folder)";                                                     \
  } while (0)

// A fresh empty folder removed when the object goes out of scope.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};
// Runs the built `umbra` executable (UMBRA_BIN) with `args`, capturing its output.
CommandResult RunUmbra(const std::vector<std::string>& args);
// The same, killed after `seconds` (exit code 137: it hung); for tests of work that must be bounded.
CommandResult RunUmbraWithin(int seconds, const std::vector<std::string>& args);
// Runs `argv` (after `launcher`, shell words such as "mpirun -np 2", may be empty), killed after `seconds`
// when > 0.
CommandResult RunProgramWithin(int seconds, const std::string& launcher,
                               const std::vector<std::string>& argv);

// Names of the files in a folder (for "no partial output left behind" checks).
std::vector<std::string> ListDir(const std::string& dir);

void WriteTextFile(const std::string& path, const std::string& text);
std::string ReadTextFile(const std::string& path);

// A byte string from byte values, for protocol fixtures: Bytes({0x55, 0x54, 0x0d}).
std::string Bytes(std::initializer_list<int> bytes);

}  // namespace umbra::testing
