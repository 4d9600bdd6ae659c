// The partition and reduction logic of core/communicator.h, with ranks as threads (tests/support).
#include "core/communicator.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <mutex>

#include "core/atomic_file.h"
#include "tests/support/test_support.h"
#include "tests/support/thread_ranks.h"

namespace umbra {
namespace {

TEST(Partition, CoversEveryItemOnceInOrderAndBalanced) {
  for (long count : {0L, 1L, 7L, 64L, 1000L, 1001L})
    for (int parts : {1, 2, 3, 8, 64})
      for (long granularity : {1L, 64L}) {
        const std::vector<IndexRange> ranges = Partitions(count, parts, granularity);
        ASSERT_EQ(static_cast<int>(ranges.size()), parts);
        long next = 0, smallest = count, largest = 0;
        for (const IndexRange& r : ranges) {
          EXPECT_EQ(r.begin, next) << count << " items, " << parts << " parts";
          EXPECT_GE(r.end, r.begin);
          if (r.end < count) {
            EXPECT_EQ(r.end % granularity, 0) << "a part ends inside a group";
          }
          next = r.end;
          const long groups = (r.size() + granularity - 1) / granularity;
          smallest = std::min(smallest, groups), largest = std::max(largest, groups);
        }
        EXPECT_EQ(next, count);
        // Balanced: the parts' numbers of groups differ by at most one.
        EXPECT_LE(largest - smallest, 1) << count << " items, " << parts << " parts";
      }
  EXPECT_EQ(Partition(10, 3, 0).size(), 4);
  EXPECT_EQ(Partition(10, 3, 2).begin, 7);
}

TEST(Communicator, LocalGathersItsOwnBlockAndSumsItself) {
  LocalCommunicator local;
  const std::vector<double> in = {1.5, 2.5, 3.5};
  std::vector<double> out(3, 0.0);
  AllGatherRanges<double>(local, in, Partitions(3, 1), 1, out);
  EXPECT_EQ(out, in);
  EXPECT_EQ(OrderedSum(local, 0.25), 0.25);
  EXPECT_TRUE(local.is_root());
}

TEST(Communicator, ThreadRanksGatherInRankOrderAndSumInRankOrder) {
  constexpr int kRanks = 4;
  const long count = 10;
  std::mutex mutex;
  std::vector<std::vector<int>> gathered(kRanks);
  std::vector<double> sums(kRanks);
  testing::RunOnThreadRanks(kRanks, [&](Communicator& comm) {
    const std::vector<IndexRange> ranges = Partitions(count, comm.size());
    const IndexRange mine = ranges[comm.rank()];
    std::vector<int> local;  // two items per index: (index, rank)
    for (long i = mine.begin; i < mine.end; ++i) local.insert(local.end(), {int(i), comm.rank()});
    std::vector<int> all(2 * count, -1);
    AllGatherRanges<int>(comm, local, ranges, 2, all);
    // Rank order: ((1e16 + 1) - 1e16) + 1 = 1 in doubles; other orders give 0 or 2.
    const double parts[kRanks] = {1e16, 1.0, -1e16, 1.0};
    const double sum = OrderedSum(comm, parts[comm.rank()]);
    std::lock_guard<std::mutex> lock(mutex);
    gathered[comm.rank()] = all;
    sums[comm.rank()] = sum;
  });
  const double expected = ((1e16 + 1.0) + -1e16) + 1.0;
  for (int r = 0; r < kRanks; ++r) {
    for (long i = 0; i < count; ++i) {
      EXPECT_EQ(gathered[r][2 * i], i);
      EXPECT_EQ(gathered[r][2 * i + 1], [&] {
        const auto ranges = Partitions(count, kRanks);
        for (int k = 0; k < kRanks; ++k)
          if (i >= ranges[k].begin && i < ranges[k].end) return k;
        return -1;
      }());
    }
    EXPECT_EQ(sums[r], expected) << "rank " << r;
  }
}

TEST(Communicator, ScopedDefaultRestoresThePrevious) {
  testing::RankOnlyCommunicator one(1, 2), two(2, 3);
  EXPECT_EQ(DefaultCommunicator().size(), 1);
  {
    ScopedDefaultCommunicator a(&one);
    EXPECT_EQ(DefaultCommunicator().rank(), 1);
    {
      ScopedDefaultCommunicator b(&two);
      EXPECT_EQ(DefaultCommunicator().rank(), 2);
    }
    EXPECT_EQ(DefaultCommunicator().rank(), 1);
  }
  EXPECT_EQ(DefaultCommunicator().size(), 1);
}

TEST(Communicator, OnlyRankZeroWritesTheOutputsOfACommandRunTogether) {
  testing::TempDir dir;
  testing::RankOnlyCommunicator second(1, 2);
  {
    ScopedDefaultCommunicator scope(&second);
    ASSERT_TRUE(WriteBytesAtomically(dir.file("a.txt"), "rank 1").ok());
    ASSERT_TRUE(WriteFolderAtomically(dir.file("out"), [](const std::string& staging) {
                  return WriteBytesAtomically(staging + "/r.json", "{}");
                }).ok());
  }
  EXPECT_TRUE(testing::ListDir(dir.path()).empty());
  ASSERT_TRUE(WriteBytesAtomically(dir.file("a.txt"), "rank 0").ok());
  EXPECT_EQ(testing::ReadTextFile(dir.file("a.txt")), "rank 0");
}

}  // namespace
}  // namespace umbra
