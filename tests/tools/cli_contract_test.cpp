// The CLI contract of docs/contracts.md, command by command: --quiet prints nothing on stdout, --json one
// object per line and errors as JSON on stderr, exit code 2 for bad usage, the overwrite policy (--force),
// progress only on a terminal, text summaries rounded with units, and the man page and bash completion
// listing every command and option.
#include <gtest/gtest.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "tests/support/test_support.h"

namespace umbra {
namespace {

namespace fs = std::filesystem;
using testing::RunUmbra;
using testing::TempDir;

// A small confocal capture of the letter T, its truth mesh and a flat-field capture, made once.
class CliContract : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    for (const auto& [scene, out] : {std::pair{"builtin:T", "c.h5"}, {"builtin:plate", "flat.h5"}}) {
      const auto r = RunUmbra({"simulate", "-q", "--scene", scene, "--grid", "8x8", "--bins", "128",
                               "--bin-width-ps", "32", "--photons", "2e4", "--out", file(out), "--scene-out",
                               file(std::string(out) + ".ply")});
      ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    const auto r =
        RunUmbra({"reconstruct", "-q", "--method", "lct", "--in", file("c.h5"), "--out", file("r")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    testing::WriteTextFile(file("plan.json"), R"({"mode": "confocal", "grid": [2, 2], "wall_size_m": 0.4,
        "dwell_s": 0.001, "bins": 32, "bin_width_ps": 16})");
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string file(const std::string& name) { return dir_->file(name); }
  static std::vector<std::string> Acquire(const std::string& out) {
    return {
        "acquire", "--scanner",       "sim,settle_ms=0", "--tagger", "sim:scene=builtin:T,seed=1,speed=max",
        "--plan",  file("plan.json"), "--out",           out};
  }
  static TempDir* dir_;
};
TempDir* CliContract::dir_ = nullptr;

// Every command that writes, with fresh outputs named after `tag` (folders for reconstruct and diagnose).
std::vector<std::vector<std::string>> WritingCommands(const std::string& tag,
                                                      std::string (*file)(const std::string&)) {
  return {
      {"convert", file("c.h5"), file(tag + "_convert.h5")},
      {"simulate", "--scene", "builtin:T", "--grid", "4x4", "--bins", "64", "--bin-width-ps", "64", "--out",
       file(tag + "_sim.h5")},
      {"reconstruct", "--method", "fk", "--in", file("c.h5"), "--out", file(tag + "_recon")},
      {"evaluate", "--recon", file("r"), "--truth", file("c.h5.ply"), "--out", file(tag + "_eval.json")},
      {"calibrate", "--kind", "gain", "--in", file("flat.h5"), "--out", file(tag + "_cal.json")},
  };
}

TEST_F(CliContract, QuietPrintsNothingOnStdoutForEveryCommand) {
  std::vector<std::vector<std::string>> commands = WritingCommands("quiet", &CliContract::file);
  commands.push_back({"info", file("c.h5"), file("r")});
  commands.push_back({"devices"});
  commands.push_back(Acquire(file("quiet_scan.h5")));
  for (std::vector<std::string> args : commands) {
    SCOPED_TRACE(args[0]);
    args.push_back("--quiet");
    const auto r = RunUmbra(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(r.err, "");  // no progress either (and stderr is no terminal here)
    // Without --quiet the same command prints its summary (the outputs exist now: --force).
    args.back() = "--force";
    if (args[0] == "info" || args[0] == "devices") args.pop_back();
    if (args[0] == "acquire") continue;  // acquire never replaces a recording
    const auto loud = RunUmbra(args);
    EXPECT_EQ(loud.exit_code, 0) << loud.err;
    EXPECT_NE(loud.out, "");
  }
}

TEST_F(CliContract, JsonIsOneObjectPerLineAndFile) {
  std::vector<std::vector<std::string>> commands = WritingCommands("json", &CliContract::file);
  commands.push_back({"devices"});
  commands.push_back(Acquire(file("json_scan.h5")));
  for (std::vector<std::string> args : commands) {
    SCOPED_TRACE(args[0]);
    args.push_back("--json");
    const auto r = RunUmbra(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_FALSE(r.out.empty());
    EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << "one line: " << r.out;
    EXPECT_TRUE(nlohmann::json::parse(r.out).is_object());
  }
  const auto r = RunUmbra({"info", "--json", file("c.h5"), file("r"), file("c.h5.ply")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(r.out);
  std::vector<std::string> formats;
  for (std::string line; std::getline(lines, line);) formats.push_back(nlohmann::json::parse(line)["format"]);
  EXPECT_EQ(formats, (std::vector<std::string>{"native", "reconstruction", "ply"}));
}

TEST_F(CliContract, ErrorsAreJsonOnStderrWithJson) {
  const auto runtime = RunUmbra({"info", "--json", file("missing.h5")});
  EXPECT_EQ(runtime.exit_code, 1);
  EXPECT_EQ(runtime.out, "");
  const auto j = nlohmann::json::parse(runtime.err);
  EXPECT_EQ(j["exit_code"], 1);
  EXPECT_EQ(j["command"], "info");
  EXPECT_NE(j["error"].get<std::string>().find("missing.h5"), std::string::npos);
  const auto usage = RunUmbra({"reconstruct", "--json", "--method", "magic", "--in", "a", "--out", "b"});
  EXPECT_EQ(usage.exit_code, 2);
  const auto u = nlohmann::json::parse(usage.err);
  EXPECT_EQ(u["exit_code"], 2);
  EXPECT_NE(u["error"].get<std::string>().find("magic"), std::string::npos);
  // Without --json the error stays one line of text.
  const auto text = RunUmbra({"info", file("missing.h5")});
  EXPECT_EQ(text.err.rfind("umbra info: ", 0), 0u) << text.err;
}

TEST_F(CliContract, BadUsageExitsTwoEverywhere) {
  const std::string out = file("never");
  const std::vector<std::vector<std::string>> bad = {
      {"reconstruct", "--method", "magic", "--in", file("c.h5"), "--out", out},  // unknown method
      {"reconstruct", "--method", "lct", "--in", file("c.h5"), "--out", out, "--surface", "voxels"},
      {"reconstruct", "--method", "synthesis", "--in", file("c.h5"), "--out", out, "--loss", "l3"},
      {"reconstruct", "--method", "bp", "--in", file("c.h5"), "--out", out, "--volume", "1,2"},
      {"reconstruct", "--method", "lct", "--in", file("c.h5")},  // --out missing
      {"simulate", "--scene", "builtin:T", "--out", out, "--brdf", "velvet"},
      {"simulate", "--scene", "builtin:T", "--out", out, "--grid", "8by8"},
      {"simulate", "--scene", "builtin:T", "--out", out, "--offset", "1,2"},
      {"simulate", "--out", out},  // --scene missing
      {"calibrate", "--kind", "colour", "--in", file("c.h5"), "--out", out},
      {"calibrate", "--kind", "irf", "--in", file("c.h5"), "--out", out, "--irf-model", "lorentz"},
      {"convert", file("c.h5"), out, "--length-unit", "mm"},
      {"acquire", "--scanner", "sim", "--tagger", "sim", "--plan", file("plan.json"), "--out", out, "--mode",
       "t4"},
      {"diagnose", "--in", file("c.h5"), "--out", out},  // no scene
      {"info"},
      {"nonsense"},
  };
  for (const auto& args : bad) {
    SCOPED_TRACE(args[0] + " " + (args.size() > 2 ? args.back() : ""));
    const auto r = RunUmbra(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST_F(CliContract, EveryWritingCommandRefusesAnExistingOutputUnlessForce) {
  // The outputs exist (empty files; folders with a file in them): each command refuses and leaves them as
  // they were, then replaces them with --force.
  std::vector<std::vector<std::string>> commands = WritingCommands("over", &CliContract::file);
  commands.push_back(
      {"diagnose", "--in", file("c.h5"), "--scene", file("c.h5.ply"), "--out", file("over_diag")});
  commands.push_back({"calibrate", "--kind", "gain", "--in", file("flat.h5"), "--out", file("over_cal2.json"),
                      "--plot", file("over_plot.png")});
  for (const auto& args : commands) {
    SCOPED_TRACE(args[0]);
    if (args[0] == "calibrate" && args.back().ends_with(".json")) continue;  // cal.json merges (below)
    std::string output;
    for (size_t i = 0; i + 1 < args.size(); ++i)
      if (args[i] == "--out" || args[i] == "--plot") output = args[i + 1];
    if (args[0] == "convert") output = args[2];
    const bool folder = args[0] == "reconstruct" || args[0] == "diagnose";
    if (folder) {
      fs::create_directories(output);
      testing::WriteTextFile(output + "/keep.txt", "mine");
    } else {
      testing::WriteTextFile(output, "mine");
    }
    const std::string kept = folder ? output + "/keep.txt" : output;
    const auto r = RunUmbra(args);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(output), std::string::npos) << r.err;
    EXPECT_EQ(testing::ReadTextFile(kept), "mine");
    if (args[0] == "diagnose") continue;  // its run is long; the refusal is what is tested here
    if (args[0] == "calibrate" && args.back().ends_with(".png")) continue;  // gain draws no plot
    std::vector<std::string> forced = args;
    forced.push_back("--force");
    forced.push_back("-q");
    const auto f = RunUmbra(forced);
    EXPECT_EQ(f.exit_code, 0) << f.err;
    if (!folder) EXPECT_NE(testing::ReadTextFile(output), "mine");
    if (folder) EXPECT_TRUE(fs::exists(output + "/report.json"));
  }
  // An empty output folder holds nothing to lose: no --force needed.
  fs::create_directories(file("empty_recon"));
  EXPECT_EQ(
      RunUmbra({"reconstruct", "-q", "--method", "lct", "--in", file("c.h5"), "--out", file("empty_recon")})
          .exit_code,
      0);
  // calibrate merges into an existing cal.json: each kind replaces its own keys, the others stay.
  testing::WriteTextFile(file("merge.json"), R"({"sensor_model": {"dead_time_ns": 77}})");
  EXPECT_EQ(
      RunUmbra({"calibrate", "-q", "--kind", "gain", "--in", file("flat.h5"), "--out", file("merge.json")})
          .exit_code,
      0);
  const auto merged = nlohmann::json::parse(testing::ReadTextFile(file("merge.json")));
  EXPECT_EQ(merged["sensor_model"]["dead_time_ns"], 77);
  EXPECT_EQ(merged["sensor_model"]["gain"].size(), 64u);
  // acquire never replaces a recording.
  testing::WriteTextFile(file("kept_scan.h5"), "mine");
  EXPECT_EQ(RunUmbra(Acquire(file("kept_scan.h5"))).exit_code, 1);
  EXPECT_EQ(testing::ReadTextFile(file("kept_scan.h5")), "mine");
}

TEST_F(CliContract, InfoDescribesAReconstructionFolder) {
  const auto r = RunUmbra({"info", "--json", file("r")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "reconstruction");
  EXPECT_EQ(j["method"], "lct");
  EXPECT_EQ(j["volume"]["voxels"].size(), 3u);
  EXPECT_EQ(j["volume"]["voxels"][0], 8);  // lct works on the 8x8 scan grid
  ASSERT_EQ(j["depth_range_m"].size(), 2u);
  EXPECT_LT(j["depth_range_m"][0].get<double>(), j["depth_range_m"][1].get<double>());
  const auto keys = j["report_keys"].get<std::set<std::string>>();
  for (const char* key : {"method", "parameters", "timings_s"}) EXPECT_TRUE(keys.count(key)) << key;
  const auto files = j["files"].get<std::set<std::string>>();
  EXPECT_TRUE(files.count("volume.h5") && files.count("depth.png"));
  const auto text = RunUmbra({"info", file("r")});
  EXPECT_NE(text.out.find("method: lct"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("depth range: ["), std::string::npos) << text.out;
}

TEST_F(CliContract, TextSummariesAreRoundedWithUnits) {
  UMBRA_REQUIRE_SHARED_DATA("lct/data_exit_sign.mat");
  const auto r = RunUmbra({"info", testing::SharedDataPath("lct/data_exit_sign.mat")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("bin width: 4 ps"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("x: [-0.39375, 0.39375]"), std::string::npos) << r.out;  // 0.39375000000000004 in JSON
  EXPECT_FALSE(std::regex_search(r.out, std::regex(R"(\.\d*[1-9]\d{5,})"))) << r.out;
  const auto j = RunUmbra({"info", "--json", testing::SharedDataPath("lct/data_exit_sign.mat")});
  EXPECT_NEAR(nlohmann::json::parse(j.out)["wall_extent_m"]["x"][1].get<double>(), 0.39375, 1e-12);
}

// Runs umbra with stderr (and stdout) on a pseudo-terminal; returns what the terminal showed.
std::string RunOnTerminal(const std::vector<std::string>& args) {
  int master = -1;
  const pid_t pid = forkpty(&master, nullptr, nullptr, nullptr);
  if (pid == 0) {
    std::vector<char*> argv;
    const char* bin = std::getenv("UMBRA_BIN");
    argv.push_back(const_cast<char*>(bin));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(bin, argv.data());
    _exit(127);
  }
  std::string shown;
  char buf[4096];
  for (ssize_t n; (n = read(master, buf, sizeof buf)) > 0;) shown.append(buf, n);
  int status = 0;
  waitpid(pid, &status, 0);
  close(master);
  return shown;
}

TEST_F(CliContract, ProgressOnATerminalOnlyAndNotWithQuietOrJson) {
  // A non-confocal capture: phasor takes the pair-wise propagation (the long one on galvo scans).
  ASSERT_EQ(RunUmbra({"simulate", "-q", "--scene", "builtin:T", "--grid", "6x6", "--laser-grid", "2x2",
                      "--bins", "128", "--bin-width-ps", "32", "--out", file("nc.h5"), "--force"})
                .exit_code,
            0);
  auto recon = [&](const std::string& flag) {
    std::vector<std::string> a = {"reconstruct", "--method",    "phasor", "--voxels",         "16",
                                  "--in",        file("nc.h5"), "--out",  file("nc_" + flag), "--force"};
    if (!flag.empty()) a.push_back(flag);
    return a;
  };
  const std::string shown = RunOnTerminal(recon(""));
  EXPECT_NE(shown.find("reconstruct phasor: propagation  256/256  100%"), std::string::npos) << shown;
  EXPECT_EQ(RunOnTerminal(recon("--quiet")), "");
  const std::string json = RunOnTerminal(recon("--json"));
  EXPECT_EQ(json.find("propagation"), std::string::npos) << json;
  // Not a terminal: no progress on stderr.
  const auto piped = RunUmbra(recon(""));
  EXPECT_EQ(piped.exit_code, 0);
  EXPECT_EQ(piped.err, "");
  // The path tracer and the fits report too.
  EXPECT_NE(
      RunOnTerminal({"simulate", "--scene", "builtin:T", "--grid", "4x4", "--bins", "64", "--bin-width-ps",
                     "64", "--bounces", "4", "--samples", "20000", "--out", file("pt.h5"), "--force"})
          .find("simulate: path tracing"),
      std::string::npos);
  const std::string jitter = testing::SharedDataPath("irf/jitter.mat");
  if (!jitter.empty())
    EXPECT_NE(
        RunOnTerminal({"calibrate", "--kind", "irf", "--in", jitter, "--out", file("pcal.json"), "--force"})
            .find("calibrate irf: read, fit  2/2  100%"),
        std::string::npos);
}

// The options each command's --help lists ("--name" words of its option lines).
std::set<std::string> HelpOptions(const std::string& command) {
  const auto r = RunUmbra({command, "--help"});
  std::set<std::string> names;
  const std::regex option(R"((^|[ ,])(--?[a-zA-Z][a-zA-Z0-9-]*))");
  std::istringstream lines(r.out);
  bool in_options = false;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("OPTIONS:", 0) == 0 || line.find("Options:") != std::string::npos) in_options = true;
    if (!in_options || line.size() < 3 || line[0] != ' ') continue;
    const std::string head = line.substr(0, line.find("  ", 2));  // the names column
    for (std::sregex_iterator it(head.begin(), head.end(), option), end; it != end; ++it)
      names.insert((*it)[2]);
  }
  return names;
}

TEST_F(CliContract, ManPageAndBashCompletionListEveryCommandAndOption) {
  const auto completion = RunUmbra({"--completion", "bash"});
  ASSERT_EQ(completion.exit_code, 0) << completion.err;
  const auto man = RunUmbra({"--man"});
  ASSERT_EQ(man.exit_code, 0) << man.err;
  EXPECT_EQ(man.out.rfind(".TH UMBRA 1", 0), 0u);
  std::string man_text = std::regex_replace(man.out, std::regex(R"(\\-)"), "-");
  const auto top = RunUmbra({"--help"});
  std::vector<std::string> commands;
  const std::regex command_line(R"(^  ([a-z]+)\s)");
  std::istringstream lines(top.out);
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (std::regex_search(line, m, command_line)) commands.push_back(m[1]);
  }
  ASSERT_GE(commands.size(), 9u) << top.out;
  for (const std::string& c : commands) {
    SCOPED_TRACE(c);
    EXPECT_NE(completion.out.find("    " + c + ") opts=\""), std::string::npos);
    EXPECT_NE(man_text.find(".SS " + c + "\n"), std::string::npos);
    const std::set<std::string> options = HelpOptions(c);
    EXPECT_GE(options.size(), 3u);  // at least --help, --json, --quiet
    const size_t at = completion.out.find("    " + c + ") opts=\"");
    const size_t open = completion.out.find('"', at) + 1;
    const std::string list = " " + completion.out.substr(open, completion.out.find('"', open) - open) + " ";
    const size_t section = man_text.find(".SS " + c + "\n");
    const std::string man_section = man_text.substr(section, man_text.find(".SS ", section + 4) - section);
    for (const std::string& o : options) {
      EXPECT_NE(list.find(" " + o + " "), std::string::npos) << o << " not in " << list;
      EXPECT_NE(man_section.find(o), std::string::npos) << o;
    }
  }
  // The build writes the same files it installs.
  const fs::path share = fs::path(std::getenv("UMBRA_BIN")).parent_path().parent_path() / "share";
  EXPECT_EQ(testing::ReadTextFile((share / "man/man1/umbra.1").string()), man.out);
  EXPECT_EQ(testing::ReadTextFile((share / "bash-completion/completions/umbra").string()), completion.out);
}

}  // namespace
}  // namespace umbra
