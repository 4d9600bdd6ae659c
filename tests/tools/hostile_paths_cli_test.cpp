// Issue 18 through the `umbra` executable: outputs that are inputs, devices or each other are refused before
// any work; readers refuse FIFOs instead of blocking; a full disk gives one error, no crash and no file at
// the destination; multi-file outputs appear together or not at all; acquire leaves nothing when it measured
// nothing and keeps its journal until the capture reads back.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/capture_io.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

namespace fs = std::filesystem;
using testing::RunUmbra;
using testing::TempDir;

constexpr const char* kTagger = "sim:scene=builtin:T,seed=5,speed=max";

// One line on stderr, exit code 1, naming `what`.
void ExpectRefused(const testing::CommandResult& r, const std::string& what) {
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

std::string Bytes(const std::string& path) { return testing::ReadTextFile(path); }

// A small simulated capture.
void Simulate(const std::string& out, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args = {"simulate", "-q", "--scene",        "builtin:T", "--grid", "8x8",
                                   "--bins",   "64", "--bin-width-ps", "64",        "--out",  out};
  args.insert(args.end(), extra.begin(), extra.end());
  const auto r = RunUmbra(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

TEST(HostilePathsCli, ConvertRefusesToWriteOverItsInputByNameLinkOrInode) {
  TempDir dir;
  Simulate(dir.file("c.h5"));
  const std::string before = Bytes(dir.file("c.h5"));
  ExpectRefused(RunUmbra({"convert", dir.file("c.h5"), dir.file("c.h5")}), "same file");
  ExpectRefused(RunUmbra({"convert", dir.file("c.h5"), dir.path() + "/./c.h5"}), "same file");
  fs::create_hard_link(dir.file("c.h5"), dir.file("hard.h5"));
  ExpectRefused(RunUmbra({"convert", dir.file("c.h5"), dir.file("hard.h5")}), "same file");
  fs::create_symlink(dir.file("c.h5"), dir.file("link.h5"));
  ExpectRefused(RunUmbra({"convert", dir.file("link.h5"), dir.file("c.h5")}), "same file");
  ExpectRefused(RunUmbra({"convert", dir.file("c.h5"), dir.file("link.h5")}), "same file");
  EXPECT_EQ(Bytes(dir.file("c.h5")), before);
}

TEST(HostilePathsCli, ConvertRefusesAnyFileOfAGalvoFolderAsOutput) {
  UMBRA_REQUIRE_SHARED_DATA("galvo-nonconfocal");
  TempDir dir;
  const std::string src = testing::SharedDataPath("galvo-nonconfocal");
  // A copy of the folder (the shared recording itself is never a test's output).
  fs::copy(src, dir.file("g"), fs::copy_options::recursive);
  const std::string before = Bytes(dir.file("g/laserpoints.mat"));
  ExpectRefused(RunUmbra({"convert", dir.file("g"), dir.file("g/laserpoints.mat")}), "same file");
  ExpectRefused(RunUmbra({"convert", dir.file("g/data_tuan.mat"), dir.file("g/data_tuan.mat")}), "same file");
  ExpectRefused(RunUmbra({"convert", dir.file("g/data_tuan.mat"), dir.file("g/detectpoints.mat")}),
                "same file");
  EXPECT_EQ(Bytes(dir.file("g/laserpoints.mat")), before);
}

TEST(HostilePathsCli, ConvertRefusesToWriteOverAMatOrPtuInputOrItsPlan) {
  TempDir dir;
  testing::WriteTextFile(dir.file("c.mat"),
                         "MATLAB 5.0 MAT-file, refused before it is read" + std::string(90, ' '));
  const std::string mat = Bytes(dir.file("c.mat"));
  ExpectRefused(RunUmbra({"convert", dir.file("c.mat"), dir.file("c.mat")}), "same file");
  testing::WriteTextFile(dir.file("s.ptu"), std::string("PQTTTR\0\0", 8) + "not a whole PTU");
  testing::WriteTextFile(dir.file("plan.json"), R"({"mode": "confocal", "grid": [4, 4], "wall_size_m": 0.5,
      "dwell_s": 0.001, "bins": 16, "bin_width_ps": 16})");
  const std::string plan = Bytes(dir.file("plan.json"));
  ExpectRefused(RunUmbra({"convert", dir.file("s.ptu"), dir.file("s.ptu"), "--plan", dir.file("plan.json")}),
                "same file");
  ExpectRefused(
      RunUmbra({"convert", dir.file("s.ptu"), dir.file("plan.json"), "--plan", dir.file("plan.json")}),
      "same file");
  EXPECT_EQ(Bytes(dir.file("c.mat")), mat);
  EXPECT_EQ(Bytes(dir.file("s.ptu")), std::string("PQTTTR\0\0", 8) + "not a whole PTU");
  EXPECT_EQ(Bytes(dir.file("plan.json")), plan);
}

TEST(HostilePathsCli, OutputsNamingDevicesOrFifosAreRefused) {
  TempDir dir;
  Simulate(dir.file("c.h5"));
  ExpectRefused(RunUmbra({"convert", dir.file("c.h5"), "/dev/null"}), "character device");
  ExpectRefused(RunUmbra({"convert", dir.file("c.h5"), "/dev/full"}), "character device");
  ASSERT_EQ(::mkfifo(dir.file("fifo").c_str(), 0644), 0);
  ExpectRefused(RunUmbra({"convert", dir.file("c.h5"), dir.file("fifo")}), "FIFO");
  struct stat st;
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));  // still the device
}

TEST(HostilePathsCli, ReadersRefuseFifosInsteadOfBlocking) {
  TempDir dir;
  ASSERT_EQ(::mkfifo(dir.file("f.h5").c_str(), 0644), 0);
  ASSERT_EQ(::mkfifo(dir.file("f.json").c_str(), 0644), 0);
  ASSERT_EQ(::mkfifo(dir.file("f.ply").c_str(), 0644), 0);
  // Opening a FIFO for reading blocks until a writer comes: each of these would hang before the fix.
  ExpectRefused(RunUmbra({"info", dir.file("f.h5")}), "FIFO");
  ExpectRefused(RunUmbra({"convert", dir.file("f.h5"), dir.file("o.h5")}), "FIFO");
  ExpectRefused(RunUmbra({"reconstruct", "--method", "bp", "--in", dir.file("f.h5"), "--out", dir.file("r")}),
                "FIFO");
  ExpectRefused(RunUmbra({"simulate", "--scene", "builtin:T", "--sensor", dir.file("f.json"), "--out",
                          dir.file("s.h5")}),
                "FIFO");
  ExpectRefused(RunUmbra({"simulate", "--scene", dir.file("f.ply"), "--out", dir.file("s.h5")}), "FIFO");
  ExpectRefused(RunUmbra({"acquire", "--scanner", "sim", "--tagger", kTagger, "--plan", dir.file("f.json"),
                          "--out", dir.file("a.h5")}),
                "FIFO");
  EXPECT_EQ(testing::ListDir(dir.path()), (std::vector<std::string>{"f.h5", "f.json", "f.ply"}));
}

TEST(HostilePathsCli, SimulateNeverWritesOverItsSceneOrSensorModel) {
  TempDir dir;
  Simulate(dir.file("c.h5"), {"--scene-out", dir.file("scene.ply")});
  testing::WriteTextFile(dir.file("sensor.json"), "{}\n");
  const std::string scene = Bytes(dir.file("scene.ply"));
  const std::vector<std::string> base = {
      "simulate", "--scene", dir.file("scene.ply"), "--sensor", dir.file("sensor.json"), "--grid", "8x8",
      "--bins",   "64"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    return RunUmbra(args);
  };
  ExpectRefused(with({"--out", dir.file("scene.ply")}), "--scene");
  ExpectRefused(with({"--out", dir.file("sensor.json")}), "--sensor");
  ExpectRefused(with({"--out", dir.file("o.h5"), "--streak-png", dir.file("scene.ply")}), "--scene");
  ExpectRefused(with({"--out", dir.file("o.h5"), "--scene-out", dir.file("o.h5")}), "same file");
  ExpectRefused(with({"--out", dir.file("o.h5"), "--streak-png", dir.file("o.h5")}), "same file");
  EXPECT_EQ(Bytes(dir.file("scene.ply")), scene);
  EXPECT_EQ(Bytes(dir.file("sensor.json")), "{}\n");
  EXPECT_FALSE(fs::exists(dir.file("o.h5")));
}

// A small simulated capture c.h5, its truth mesh truth.ply and its reconstruction r/, for evaluate.
void SimulateAndReconstruct(const TempDir& dir) {
  Simulate(dir.file("c.h5"), {"--scene-out", dir.file("truth.ply")});
  const auto r = RunUmbra({"reconstruct", "-q", "--method", "bp", "--voxels", "16", "--in", dir.file("c.h5"),
                           "--out", dir.file("r")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

TEST(HostilePathsCli, EvaluateNeverWritesOverItsTruthOrTheReconstruction) {
  TempDir dir;
  SimulateAndReconstruct(dir);
  const std::string volume = Bytes(dir.file("r/volume.h5")), truth = Bytes(dir.file("truth.ply"));
  const std::vector<std::string> base = {"evaluate", "--recon", dir.file("r"), "--truth",
                                         dir.file("truth.ply")};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    return RunUmbra(args);
  };
  ExpectRefused(with({"--out", dir.file("truth.ply")}), "--truth");
  ExpectRefused(with({"--out", dir.file("m.json"), "--error-map", dir.file("truth.ply")}), "--truth");
  ExpectRefused(with({"--out", dir.file("r/volume.h5")}), "volume.h5");
  ExpectRefused(with({"--out", dir.file("r/report.json")}), "report.json");
  ExpectRefused(with({"--out", dir.file("m.json"), "--error-map", dir.file("r/depth.png")}), "depth.png");
  ExpectRefused(with({"--out", dir.file("m.json"), "--error-map", dir.file("m.json")}), "same file");
  EXPECT_EQ(Bytes(dir.file("r/volume.h5")), volume);
  EXPECT_EQ(Bytes(dir.file("truth.ply")), truth);
  EXPECT_FALSE(fs::exists(dir.file("m.json")));
}

TEST(HostilePathsCli, EvaluateWritesMapAndMetricsTogetherOrNeither) {
  TempDir dir;
  SimulateAndReconstruct(dir);
  // The JSON's folder does not exist: the PNG (written first) must not stay behind.
  const auto r = RunUmbra({"evaluate", "--recon", dir.file("r"), "--truth", dir.file("truth.ply"), "--out",
                           dir.file("missing/m.json"), "--error-map", dir.file("map.png")});
  ExpectRefused(r, "missing");
  EXPECT_FALSE(fs::exists(dir.file("map.png")));
}

TEST(HostilePathsCli, ReconstructRefusesAnOutputFolderHoldingItsInput) {
  TempDir dir;
  fs::create_directory(dir.file("r"));
  Simulate(dir.file("r/volume.h5"));
  const std::string before = Bytes(dir.file("r/volume.h5"));
  ExpectRefused(
      RunUmbra({"reconstruct", "--method", "bp", "--in", dir.file("r/volume.h5"), "--out", dir.file("r")}),
      "same file");
  EXPECT_EQ(Bytes(dir.file("r/volume.h5")), before);
}

TEST(HostilePathsCli, ReconstructThatFailsLeavesNoFolderItMade) {
  TempDir dir;
  Simulate(dir.file("c.h5"));
  testing::WriteTextFile(dir.file("bad.h5"), "not HDF5");
  ExpectRefused(RunUmbra({"reconstruct", "-q", "--method", "bp", "--in", dir.file("bad.h5"), "--out",
                          dir.file("new/deeper/r")}),
                "bad.h5");
  ExpectRefused(RunUmbra({"reconstruct", "-q", "--method", "bp", "--in", dir.file("c.h5"), "--volume",
                          "-1,1,-1,1,-2,-1", "--out", dir.file("new/deeper/r")}),
                "behind the wall");
  EXPECT_FALSE(fs::exists(dir.file("new")));
}

std::string WritePlan(const TempDir& dir, const std::string& extra = "") {
  const std::string path = dir.file("plan.json");
  testing::WriteTextFile(path, R"({"mode": "confocal", "grid": [4, 4], "wall_size_m": 0.5,
      "dwell_s": 0.001, "bins": 16, "bin_width_ps": 16)" +
                                   extra + "}");
  return path;
}

TEST(HostilePathsCli, AcquireRefusesSharedOutputsBeforeCreatingAnything) {
  TempDir dir;
  const std::string plan = WritePlan(dir);
  auto acquire = [&](std::vector<std::string> outs) {
    std::vector<std::string> args = {"acquire",  "-q",    "--scanner", "sim",
                                     "--tagger", kTagger, "--plan",    plan};
    args.insert(args.end(), outs.begin(), outs.end());
    return RunUmbra(args);
  };
  ExpectRefused(acquire({"--out", dir.file("a.h5"), "--ptu", dir.file("a.h5")}), "same file");
  ExpectRefused(acquire({"--out", dir.file("a.h5"), "--journal", dir.file("a.h5")}), "same file");
  ExpectRefused(acquire({"--out", dir.file("a.h5"), "--ptu", dir.file("j"), "--journal", dir.file("j")}),
                "same file");
  ExpectRefused(acquire({"--out", plan}), "--plan");
  ExpectRefused(acquire({"--out", dir.file("a.h5"), "--ptu", plan}), "--plan");
  ExpectRefused(acquire({"--out", "/dev/null"}), "device");
  EXPECT_EQ(testing::ListDir(dir.path()), std::vector<std::string>{"plan.json"});
}

TEST(HostilePathsCli, AcquireLeavesNoJournalWhenNothingWasMeasured) {
  TempDir dir;
  // The raw output cannot be created: checked with the journal, neither stays.
  std::string plan = WritePlan(dir);
  auto r = RunUmbra({"acquire", "-q", "--scanner", "sim", "--tagger", kTagger, "--plan", plan, "--out",
                     dir.file("a.h5"), "--ptu", dir.file("missing/raw.ptu")});
  ExpectRefused(r, "missing");
  EXPECT_EQ(testing::ListDir(dir.path()), std::vector<std::string>{"plan.json"});
  // A wall the mirrors cannot reach: refused before the scan starts.
  plan = WritePlan(dir);
  testing::WriteTextFile(plan, R"({"mode": "confocal", "grid": [4, 4], "wall_size_m": 3,
      "dwell_s": 0.001, "bins": 16, "bin_width_ps": 16})");
  r = RunUmbra({"acquire", "-q", "--scanner", "sim,limit_deg=5", "--tagger", kTagger, "--plan", plan, "--out",
                dir.file("a.h5"), "--ptu", dir.file("raw.ptu")});
  ExpectRefused(r, "limit_deg");  // the setting that fixes it
  EXPECT_EQ(testing::ListDir(dir.path()), std::vector<std::string>{"plan.json"});
}

TEST(HostilePathsCli, AcquireRemovesItsJournalOnlyAfterTheCaptureReadsBack) {
  TempDir dir;
  const std::string plan = WritePlan(dir);
  auto r = RunUmbra(
      {"acquire", "-q", "--scanner", "sim", "--tagger", kTagger, "--plan", plan, "--out", dir.file("a.h5")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(testing::ListDir(dir.path()), (std::vector<std::string>{"a.h5", "plan.json"}));
  auto c = ReadCapture(dir.file("a.h5"));
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->num_measurements(), 16);
}

// A tmpfs of a few hundred KB, unmounted on destruction; `ok()` is false where mounting is not permitted.
class SmallFileSystem {
 public:
  explicit SmallFileSystem(const std::string& dir, int kib) : dir_(dir) {
    fs::create_directories(dir_);
    const std::string opts = "size=" + std::to_string(kib) + "k";
    mounted_ = ::mount("tmpfs", dir_.c_str(), "tmpfs", 0, opts.c_str()) == 0;
  }
  ~SmallFileSystem() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  bool ok() const { return mounted_; }
  // Fills it up to `free_kib` KiB free.
  void Fill(int free_kib) const {
    fs::remove(dir_ + "/fill");
    const auto space = fs::space(dir_);
    const std::uintmax_t keep = static_cast<std::uintmax_t>(free_kib) * 1024;
    std::ofstream out(dir_ + "/fill", std::ios::binary);
    const std::string block(4096, '\0');
    for (std::uintmax_t n = 0; n + keep + block.size() <= space.available; n += block.size())
      out.write(block.data(), block.size());
  }

 private:
  std::string dir_;
  bool mounted_ = false;
};

TEST(HostilePathsCli, FullDiskGivesOneErrorNoCrashAndNoFileAtTheDestination) {
  TempDir dir;
  SmallFileSystem small(dir.file("full"), 256);
  if (!small.ok()) GTEST_SKIP() << "mounting a tmpfs is not permitted here (needs root)";
  Simulate(dir.file("c.h5"));
  const std::string full = dir.file("full");
  // Free space from none to nearly enough: the failure falls in the data, the metadata or the close.
  for (int free_kib : {0, 8, 24, 40, 52}) {
    SCOPED_TRACE(free_kib);
    small.Fill(free_kib);
    auto r = RunUmbra({"simulate", "-q", "--scene", "builtin:T", "--grid", "8x8", "--bins", "64",
                       "--bin-width-ps", "64", "--out", full + "/s.h5", "--streak-png", dir.file("s.png")});
    if (r.exit_code == 0) {
      EXPECT_TRUE(ReadCapture(full + "/s.h5").ok());  // it fitted: then it must be whole
    } else {
      ExpectRefused(r, "s.h5");
      EXPECT_FALSE(fs::exists(dir.file("s.png")));
    }
    r = RunUmbra({"convert", dir.file("c.h5"), full + "/c.h5"});
    if (r.exit_code == 0) {
      EXPECT_TRUE(ReadCapture(full + "/c.h5").ok());
    } else {
      ExpectRefused(r, "c.h5");
    }
    r = RunUmbra({"reconstruct", "-q", "--method", "bp", "--voxels", "16", "--in", dir.file("c.h5"), "--out",
                  full + "/a/b/r"});
    if (r.exit_code != 0) {
      EXPECT_EQ(r.exit_code, 1) << r.err;
      EXPECT_FALSE(fs::exists(full + "/a")) << "reconstruct left the folders it made";
    }
    for (const std::string& name : testing::ListDir(full))
      if (name != "fill") {
        EXPECT_TRUE(name == "s.h5" || name == "c.h5" || name == "a") << name << " left behind";
        fs::remove_all(full + "/" + name);
      }
    fs::remove(dir.file("s.png"));  // a picture written when the capture fitted: each size starts afresh
  }
}

TEST(HostilePathsCli, AcquireOntoAFullDiskKeepsItsJournalAndResumes) {
  TempDir dir;
  SmallFileSystem small(dir.file("full"), 256);
  if (!small.ok()) GTEST_SKIP() << "mounting a tmpfs is not permitted here (needs root)";
  const std::string plan = WritePlan(dir);
  const std::vector<std::string> args = {"acquire",   "-q",
                                         "--scanner", "sim",
                                         "--tagger",  kTagger,
                                         "--plan",    plan,
                                         "--out",     dir.file("full/a.h5"),
                                         "--journal", dir.file("scan.journal")};
  small.Fill(0);
  auto r = RunUmbra(args);
  ExpectRefused(r, "a.h5");
  EXPECT_NE(r.err.find("kept in"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir.file("scan.journal")));
  EXPECT_FALSE(fs::exists(dir.file("full/a.h5")));
  // Space again: the capture is written from the journal, which then goes.
  fs::remove(dir.file("full/fill"));
  std::vector<std::string> resume = args;
  resume.push_back("--resume");
  r = RunUmbra(resume);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir.file("scan.journal")));
  auto c = ReadCapture(dir.file("full/a.h5"));
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->num_measurements(), 16);
}

}  // namespace
}  // namespace umbra
