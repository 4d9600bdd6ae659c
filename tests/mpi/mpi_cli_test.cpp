// `mpirun -np 2 umbra ...`: simulate renders across the two ranks and writes what one process writes (once,
// rank 0); batch spreads its jobs over both ranks and its summary counts them all.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/capture_io.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

namespace fs = std::filesystem;

testing::CommandResult RunOnTwoRanks(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {std::getenv("UMBRA_BIN")};
  argv.insert(argv.end(), args.begin(), args.end());
  return testing::RunProgramWithin(240, UMBRA_MPI_LAUNCH, argv);
}

std::vector<std::string> Simulate(const std::string& out) {
  return {"simulate", "--scene", "builtin:S",      "--grid", "12x12",       "--wall-size", "0.8",
          "--bins",   "256",     "--bin-width-ps", "32",     "--noiseless", "--out",       out};
}

TEST(MpiCli, SimulateOnTwoRanksWritesWhatOneProcessWrites) {
  testing::TempDir dir;
  const auto one = testing::RunUmbra(Simulate(dir.file("one.h5")));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto two = RunOnTwoRanks(Simulate(dir.file("two.h5")));
  ASSERT_EQ(two.exit_code, 0) << two.out << two.err;
  // One summary (rank 0's), one capture and streak image, no staging files of rank 1.
  size_t summaries = 0;
  for (size_t at = 0; (at = two.out.find("measurements:", at)) != std::string::npos; ++at) ++summaries;
  EXPECT_EQ(summaries, 1u) << two.out;
  EXPECT_EQ(testing::ListDir(dir.path()),
            (std::vector<std::string>{"one.h5", "one_streak.png", "two.h5", "two_streak.png"}));
  Result<Capture> a = ReadCapture(dir.file("one.h5")), b = ReadCapture(dir.file("two.h5"));
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->histograms.size(), b->histograms.size());
  EXPECT_EQ(std::memcmp(a->histograms.data(), b->histograms.data(), a->histograms.size() * sizeof(float)), 0);
}

TEST(MpiCli, BatchSpreadsTheJobsOverBothRanks) {
  testing::TempDir dir;
  std::string jobs;
  for (int i = 0; i < 4; ++i)
    jobs += "simulate --scene builtin:plate --grid 4x4 --wall-size 0.6 --bins 64 --bin-width-ps 64 --seed " +
            std::to_string(i) + " --out " + dir.file("c" + std::to_string(i) + ".h5") + "\n";
  jobs += "reconstruct --method fk --in " + dir.file("missing.h5") + " --out " + dir.file("bad") + "\n";
  testing::WriteTextFile(dir.file("jobs.txt"), jobs);
  const auto r = RunOnTwoRanks({"batch", "--jobs", dir.file("jobs.txt"), "--json"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const auto s = nlohmann::json::parse(r.out);
  EXPECT_EQ(s["ranks"], 2);
  EXPECT_EQ(s["ok"], 4);
  EXPECT_EQ(s["failed"], 1);
  EXPECT_EQ(s["failures"][0]["line"], 5);
  EXPECT_NE(r.err.find("rank 0"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("rank 1"), std::string::npos) << r.err;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(fs::exists(dir.file("c" + std::to_string(i) + ".h5")));
  const auto again = RunOnTwoRanks({"batch", "--jobs", dir.file("jobs.txt"), "--json"});
  const auto s2 = nlohmann::json::parse(again.out);
  EXPECT_EQ(s2["skipped"], 4);
  EXPECT_EQ(s2["failed"], 1);
}

TEST(MpiCli, ABadJobListStopsEveryRankWithOneMessage) {
  testing::TempDir dir;
  testing::WriteTextFile(dir.file("jobs.txt"), "reconstruct --method fk --in x.h5\n");
  const auto r = RunOnTwoRanks({"batch", "--jobs", dir.file("jobs.txt")});
  EXPECT_EQ(r.exit_code, 1) << r.err;  // not 137: no rank is left waiting
  const std::string message = "jobs.txt:1: the job has no --out";
  const size_t first = r.err.find(message);
  ASSERT_NE(first, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(message, first + 1), std::string::npos) << "reported by more than rank 0: " << r.err;
}

}  // namespace
}  // namespace umbra
