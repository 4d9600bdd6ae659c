#include "tests/support/test_support.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace umbra::testing {

namespace fs = std::filesystem;

std::string SharedDataDir() {
  const char* env = std::getenv("UMBRA_SHARED_DATA");
  if (env && fs::is_directory(env)) return env;
  return "";
}

std::string SharedDataPath(const std::string& relative) {
  const std::string dir = SharedDataDir();
  if (dir.empty()) return "";
  const std::string p = dir + "/" + relative;
  return fs::exists(p) ? p : "";
}

TempDir::TempDir() {
  std::string templ = (fs::temp_directory_path() / "umbra-test-XXXXXX").string();
  if (!::mkdtemp(templ.data())) throw std::runtime_error("cannot create a temporary folder");
  path_ = templ;
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

namespace {
std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
}  // namespace

CommandResult RunUmbra(const std::vector<std::string>& args) { return RunUmbraWithin(0, args); }

CommandResult RunUmbraWithin(int seconds, const std::vector<std::string>& args) {
  const char* bin = std::getenv("UMBRA_BIN");
  if (!bin) {
    CommandResult r;
    r.err = "UMBRA_BIN is not set";
    return r;
  }
  std::vector<std::string> argv = {bin};
  argv.insert(argv.end(), args.begin(), args.end());
  return RunProgramWithin(seconds, "", argv);
}

CommandResult RunProgramWithin(int seconds, const std::string& launcher,
                               const std::vector<std::string>& argv) {
  CommandResult r;
  TempDir tmp;
  std::string cmd = seconds > 0 ? "timeout -s KILL " + std::to_string(seconds) + " " : "";
  cmd += launcher;
  for (const auto& a : argv) cmd += " " + ShellQuote(a);
  cmd += " </dev/null >" + tmp.file("out") + " 2>" + tmp.file("err");
  const int status = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = Slurp(tmp.file("out"));
  r.err = Slurp(tmp.file("err"));
  return r;
}

std::vector<std::string> ListDir(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

void WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string ReadTextFile(const std::string& path) { return Slurp(path); }

std::string Bytes(std::initializer_list<int> bytes) {
  std::string s;
  for (int b : bytes) s.push_back(static_cast<char>(b));
  return s;
}

}  // namespace umbra::testing
