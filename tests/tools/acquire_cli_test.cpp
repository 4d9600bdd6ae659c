// End to end through the `umbra` executable: a simulated scan of the letter T, killed (SIGKILL) twice and
// resumed, equals the uninterrupted scan bit for bit (capture and raw PTU), and `umbra reconstruct` + `umbra
// evaluate` recover the letter from it.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "core/capture_io.h"
#include "core/json_io.h"
#include "core/mesh_io.h"
#include "sim/scenes.h"
#include "tests/acquisition/ptu_test_util.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

namespace fs = std::filesystem;

constexpr const char* kTagger = "sim:scene=builtin:T,seed=11,speed=max";
constexpr const char* kScanner = "sim,limit_deg=30";

std::vector<std::string> AcquireArgs(const testing::TempDir& dir, const std::string& out) {
  return {"acquire",  "--quiet",     "--scanner", kScanner,
          "--tagger", kTagger,       "--plan",    dir.file("plan.json"),
          "--out",    dir.file(out), "--ptu",     dir.file(out + ".ptu")};
}

// Starts `umbra acquire`, waits until its journal holds more than `points` points, then kills it with
// SIGKILL (no chance to clean up). Returns false when the scan finished before it could be killed.
bool KillMidScan(const testing::TempDir& dir, const std::string& out, size_t journal_bytes) {
  const std::vector<std::string> args = AcquireArgs(dir, out);
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    std::string bin = std::getenv("UMBRA_BIN");
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    copy.push_back("--resume");
    if (!fs::exists(dir.file(out + ".journal"))) copy.pop_back();
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    freopen("/dev/null", "w", stdout);
    execv(bin.c_str(), argv.data());
    _exit(127);
  }
  const std::string journal = dir.file(out + ".journal");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    std::error_code ec;
    if (fs::exists(journal, ec) && fs::file_size(journal, ec) > journal_bytes) break;
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFSIGNALED(status);
}

TEST(AcquireCli, KilledTwiceAndResumedEqualsUninterruptedAndRecoversTheLetter) {
  testing::TempDir dir;
  testing::WriteTextFile(dir.file("plan.json"),
                         R"({"mode": "confocal", "grid": [24, 24], "wall_size_m": 0.8, "order": "serpentine",
                             "dwell_s": 0.01, "bins": 256, "bin_width_ps": 16})");
  const auto full = testing::RunUmbra(AcquireArgs(dir, "full.h5"));
  ASSERT_EQ(full.exit_code, 0) << full.err;

  // Each point is 256 counts of 4 bytes plus 36 bytes of framing; kill after about 100 and 300 points.
  const size_t point_bytes = 256 * 4 + 36;
  ASSERT_TRUE(KillMidScan(dir, "resumed.h5", 100 * point_bytes)) << "the scan ended before the first kill";
  ASSERT_TRUE(fs::exists(dir.file("resumed.h5.journal")));
  EXPECT_FALSE(fs::exists(dir.file("resumed.h5")));
  ASSERT_TRUE(KillMidScan(dir, "resumed.h5", 300 * point_bytes)) << "the scan ended before the second kill";
  auto args = AcquireArgs(dir, "resumed.h5");
  args.push_back("--resume");
  args.push_back("--json");
  const auto resumed = testing::RunUmbra(args);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("\"points_resumed\""), std::string::npos);
  EXPECT_FALSE(fs::exists(dir.file("resumed.h5.journal")));

  auto a = ReadCapture(dir.file("full.h5"));
  auto b = ReadCapture(dir.file("resumed.h5"));
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->raw_counts, b->raw_counts);
  EXPECT_GT(b->provenance["acquisition"]["points_resumed"].get<int>(), 250);
  EXPECT_EQ(acquisition::testing::ReadPtuRecords(dir.file("full.h5.ptu")),
            acquisition::testing::ReadPtuRecords(dir.file("resumed.h5.ptu")));

  // The truth mesh of the simulated tagger's scene (its defaults: depth 0.5 m, size 0.5 m).
  auto truth = sim::MakeScene("builtin:T", sim::SceneOptions{});
  ASSERT_TRUE(truth.ok());
  ASSERT_TRUE(WritePly(*truth, dir.file("truth.ply")).ok());
  const auto recon = testing::RunUmbra(
      {"reconstruct", "--method", "lct", "--in", dir.file("resumed.h5"), "--out", dir.file("r")});
  ASSERT_EQ(recon.exit_code, 0) << recon.err;
  const auto eval = testing::RunUmbra({"evaluate", "--recon", dir.file("r"), "--truth", dir.file("truth.ply"),
                                       "--out", dir.file("metrics.json")});
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  auto metrics = ReadJsonFile(dir.file("metrics.json"));
  ASSERT_TRUE(metrics.ok());
  EXPECT_GE((*metrics)["coverage"].get<double>(), 0.8) << metrics->dump();
  EXPECT_LT((*metrics)["median_abs_depth_error_m"].get<double>(), 0.02) << metrics->dump();
}

TEST(AcquireCli, BadPlanAndBadDeviceFailWithOneLineAndNoOutput) {
  testing::TempDir dir;
  testing::WriteTextFile(dir.file("plan.json"), R"({"mode": "confocal", "grid": [4], "bins": 16})");
  auto r = testing::RunUmbra(AcquireArgs(dir, "c.h5"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("plan.json"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  testing::WriteTextFile(dir.file("plan.json"), R"({"mode": "confocal", "grid": [4, 4], "wall_size_m": 0.5,
      "dwell_s": 0.001, "bins": 16, "bin_width_ps": 16})");
  r = testing::RunUmbra({"acquire", "--scanner", "serial:/dev/nonexistent-umbra?protocol=udac", "--tagger",
                         kTagger, "--plan", dir.file("plan.json"), "--out", dir.file("c.h5")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("/dev/nonexistent-umbra"), std::string::npos) << r.err;
  EXPECT_EQ(testing::ListDir(dir.path()), std::vector<std::string>{"plan.json"});
}

// --mode t2: the tagger streams timetags (and the sync as records); the capture is histogrammed from them.
// --binning and --sync-divider reach the tagger.
TEST(AcquireCli, TaggerModeBinningAndSyncDivider) {
  testing::TempDir dir;
  testing::WriteTextFile(dir.file("plan.json"), R"({"mode": "confocal", "grid": [4, 4], "wall_size_m": 0.5,
      "dwell_s": 0.002, "bins": 128, "bin_width_ps": 32})");
  auto args = AcquireArgs(dir, "t2.h5");
  args.insert(args.end(), {"--mode", "t2"});
  const auto r = testing::RunUmbra(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto capture = ReadCapture(dir.file("t2.h5"));
  ASSERT_TRUE(capture.ok()) << capture.status().message();
  EXPECT_EQ(capture->provenance["command"]["mode"], "t2");
  EXPECT_EQ(capture->provenance["acquisition"]["record_type"], "0x00010207");
  std::uint64_t total = 0;
  for (auto c : capture->raw_counts) total += c;
  EXPECT_GT(total, 100u);
  args.back() = "t4";
  EXPECT_EQ(testing::RunUmbra(args).exit_code, 2);

  // T3 with 2^1 binning (8 ps dtimes under the 32 ps bins) and a sync divider of 2: the divided sync starts
  // a 200 ns period, so photons of every second pulse arrive 100 ns late, outside the 4 ns window: about
  // half the counts of the undivided scan.
  auto t3 = AcquireArgs(dir, "t3.h5");
  const auto full = testing::RunUmbra(t3);
  ASSERT_EQ(full.exit_code, 0) << full.err;
  auto divided_args = AcquireArgs(dir, "div.h5");
  divided_args.insert(divided_args.end(), {"--binning", "1", "--sync-divider", "2"});
  const auto divided = testing::RunUmbra(divided_args);
  ASSERT_EQ(divided.exit_code, 0) << divided.err;
  auto a = ReadCapture(dir.file("t3.h5")), b = ReadCapture(dir.file("div.h5"));
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(b->provenance["command"]["sync_divider"], 2);
  std::uint64_t ta = 0, tb = 0;
  for (auto c : a->raw_counts) ta += c;
  for (auto c : b->raw_counts) tb += c;
  EXPECT_NEAR(static_cast<double>(tb) / static_cast<double>(ta), 0.5, 0.1) << ta << " " << tb;
  divided_args.back() = "3";
  const auto bad = testing::RunUmbra(divided_args);
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("power of two"), std::string::npos) << bad.err;
}

// Non-confocal: a detection galvo points the SPAD; without one the plan is refused before anything is
// written.
TEST(AcquireCli, NonConfocalNeedsAndUsesADetectScanner) {
  testing::TempDir dir;
  testing::WriteTextFile(dir.file("nc.json"), R"({"mode": "nonconfocal", "laser_grid": [2, 1], "grid": [2, 2],
      "wall_size_m": 0.5, "dwell_s": 0.001, "bins": 64, "bin_width_ps": 64})");
  const std::vector<std::string> args = {"acquire",  "--quiet",        "--scanner", "sim",
                                         "--tagger", kTagger,          "--plan",    dir.file("nc.json"),
                                         "--out",    dir.file("nc.h5")};
  auto r = testing::RunUmbra(args);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--detect-scanner"), std::string::npos) << r.err;
  EXPECT_EQ(testing::ListDir(dir.path()), std::vector<std::string>{"nc.json"});
  std::vector<std::string> with = args;
  with.insert(with.end(), {"--detect-scanner", "sim,role=detect"});
  r = testing::RunUmbra(with);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto capture = ReadCapture(dir.file("nc.h5"));
  ASSERT_TRUE(capture.ok()) << capture.status().message();
  EXPECT_EQ(capture->geometry.layout, ScanLayout::kLaserSensorGrids);
  EXPECT_EQ(capture->num_measurements(), 8);
  EXPECT_EQ(capture->provenance["command"]["detect_scanner"], "sim,role=detect");
}

}  // namespace
}  // namespace umbra
