// `umbra batch --jobs FILE` in one process: jobs run in order, a failed job is reported without stopping
// the others, a rerun skips finished jobs, an edited job runs again, a bad job list runs nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/test_support.h"

namespace umbra {
namespace {

namespace fs = std::filesystem;
using testing::RunUmbra;

std::string SimulateJob(const std::string& out, int seed) {
  return "simulate --scene builtin:plate --grid 4x4 --wall-size 0.6 --bins 64 --bin-width-ps 64 --photons "
         "1e4 "
         "--seed " +
         std::to_string(seed) + " --out " + out;
}

TEST(BatchCli, RunsEveryJobReportsTheFailedOneAndSkipsFinishedJobsOnARerun) {
  testing::TempDir dir;
  const auto made = RunUmbra({"simulate", "--scene", "builtin:plate", "--grid", "8x8", "--wall-size", "0.6",
                              "--bins", "128", "--bin-width-ps", "48", "--out", dir.file("in.h5")});
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const std::string jobs = dir.file("jobs.txt");
  testing::WriteTextFile(jobs, "# three good jobs and one that fails\n" + SimulateJob(dir.file("a.h5"), 1) +
                                   "\n\n" + SimulateJob(dir.file("b.h5"), 2) + "  # a comment\n" +
                                   "reconstruct --method bp --in " + dir.file("missing.h5") + " --out " +
                                   dir.file("bad") + "\n" + "reconstruct --method bp --in \"" +
                                   dir.file("in.h5") + "\" --out " + dir.file("bp") + "\n");
  const auto first = RunUmbra({"batch", "--jobs", jobs, "--json"});
  EXPECT_EQ(first.exit_code, 1) << first.err;
  const auto s1 = nlohmann::json::parse(first.out);  // stdout holds only the batch summary
  EXPECT_EQ(s1["jobs"], 4);
  EXPECT_EQ(s1["ok"], 3);
  EXPECT_EQ(s1["failed"], 1);
  EXPECT_EQ(s1["skipped"], 0);
  EXPECT_EQ(s1["ranks"], 1);
  ASSERT_EQ(s1["failures"].size(), 1u);
  EXPECT_EQ(s1["failures"][0]["line"], 5);
  EXPECT_NE(s1["failures"][0]["error"].get<std::string>().find("missing.h5"), std::string::npos);
  EXPECT_NE(first.err.find("jobs.txt:5 failed"), std::string::npos) << first.err;
  EXPECT_NE(first.err.find("1 of 4 jobs failed"), std::string::npos) << first.err;
  EXPECT_TRUE(fs::exists(dir.file("a.h5")));
  EXPECT_TRUE(fs::exists(dir.file("b.h5")));
  EXPECT_TRUE(fs::exists(dir.file("bp/report.json")));
  EXPECT_FALSE(fs::exists(dir.file("bad")));
  EXPECT_EQ(testing::ListDir(dir.file("jobs.txt.state")).size(), 3u);  // one marker per finished job

  // Rerun: the finished jobs are skipped (their outputs untouched), the failed one runs again.
  const auto before = fs::last_write_time(dir.file("a.h5"));
  const auto second = RunUmbra({"batch", "--jobs", jobs, "--json"});
  EXPECT_EQ(second.exit_code, 1);
  const auto s2 = nlohmann::json::parse(second.out);
  EXPECT_EQ(s2["skipped"], 3);
  EXPECT_EQ(s2["failed"], 1);
  EXPECT_EQ(s2["ok"], 0);
  EXPECT_EQ(fs::last_write_time(dir.file("a.h5")), before);

  // A finished job whose output was removed, and an edited job, run again; the fixed job succeeds.
  fs::remove(dir.file("b.h5"));
  testing::WriteTextFile(jobs, SimulateJob(dir.file("a.h5"), 3) + "\n" + SimulateJob(dir.file("b.h5"), 2) +
                                   "\nreconstruct --method bp --in " + dir.file("in.h5") + " --out " +
                                   dir.file("bad") + "\n");
  const auto third = RunUmbra({"batch", "--jobs", jobs, "--json"});
  EXPECT_EQ(third.exit_code, 0) << third.err;
  const auto s3 = nlohmann::json::parse(third.out);
  EXPECT_EQ(s3["ok"], 3);
  EXPECT_EQ(s3["skipped"], 0);
  EXPECT_TRUE(fs::exists(dir.file("bad/report.json")));
}

TEST(BatchCli, ABadJobListRunsNothingAndNamesTheLine) {
  testing::TempDir dir;
  const std::string jobs = dir.file("jobs.txt");
  const std::string good = SimulateJob(dir.file("a.h5"), 1);
  struct Case {
    std::string second_line, message;
  };
  const Case cases[] = {
      {"calibrate --kind irf --in x --out y", "'calibrate' is not a batch command"},
      {"simulate --scene builtin:plate --grid 4x4", "has no --out"},
      {SimulateJob(dir.file("a.h5"), 2), "also the output of line 1"},
      {"simulate --scene builtin:plate --no-such-option 3 --out " + dir.file("c.h5"), "no-such-option"},
      {"reconstruct --method bp --in \"unterminated --out x", "unterminated double quote"},
  };
  for (const Case& c : cases) {
    testing::WriteTextFile(jobs, good + "\n" + c.second_line + "\n");
    const auto r = RunUmbra({"batch", "--jobs", jobs});
    EXPECT_EQ(r.exit_code, 1) << c.second_line;
    EXPECT_NE(r.err.find("jobs.txt:2"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir.file("a.h5"))) << "a job ran although the list is bad: " << c.second_line;
  }
  testing::WriteTextFile(jobs, good + "\n");
  testing::WriteTextFile(dir.file("state"), "a file, not a folder");
  const auto state = RunUmbra({"batch", "--jobs", jobs, "--state", dir.file("state")});
  EXPECT_EQ(state.exit_code, 1);
  EXPECT_NE(state.err.find("--state"), std::string::npos) << state.err;
  EXPECT_FALSE(fs::exists(dir.file("a.h5")));
  const auto missing = RunUmbra({"batch", "--jobs", dir.file("none.txt")});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("none.txt"), std::string::npos);
  testing::WriteTextFile(jobs, "# nothing\n\n");
  EXPECT_NE(RunUmbra({"batch", "--jobs", jobs}).err.find("no jobs"), std::string::npos);
  EXPECT_EQ(RunUmbra({"batch"}).exit_code, 2);
  EXPECT_NE(RunUmbra({"batch", "--help"}).out.find("mpirun"), std::string::npos);
}

}  // namespace
}  // namespace umbra
