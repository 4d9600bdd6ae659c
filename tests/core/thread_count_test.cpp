// core/thread_count.h: an explicit request wins; 0 (the options' default) means every thread available.
#include "core/thread_count.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <thread>

namespace umbra {
namespace {

TEST(ThreadCount, ExplicitRequestsWinAndZeroMeansAllThreads) {
  EXPECT_EQ(ResolveThreadCount(1), 1);
  EXPECT_EQ(ResolveThreadCount(3), 3);
  const int all = ResolveThreadCount(0);
  EXPECT_GE(all, 1);
  if (std::getenv("OMP_NUM_THREADS") == nullptr && std::thread::hardware_concurrency() > 0)
    EXPECT_EQ(all, int(std::thread::hardware_concurrency()));
  EXPECT_EQ(ResolveThreadCount(-2), all);
}

}  // namespace
}  // namespace umbra
