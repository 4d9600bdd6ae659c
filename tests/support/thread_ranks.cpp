#include "tests/support/thread_ranks.h"

#include <gtest/gtest.h>

#include <condition_variable>
#include <cstring>
#include <mutex>
#include <thread>
#include <vector>

namespace umbra::testing {
namespace {

struct Shared {
  int size = 1;
  std::mutex mutex;
  std::condition_variable cv;
  int arrived = 0;
  long generation = 0;
  std::vector<char> buffer;

  void Wait() {
    std::unique_lock<std::mutex> lock(mutex);
    const long gen = generation;
    if (++arrived == size) {
      arrived = 0;
      ++generation;
      cv.notify_all();
    } else {
      cv.wait(lock, [&] { return generation != gen; });
    }
  }
};

class ThreadRankCommunicator final : public Communicator {
 public:
  ThreadRankCommunicator(Shared* shared, int rank) : shared_(shared), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return shared_->size; }
  void AllGatherBytes(const void* local, const std::vector<size_t>& bytes_per_rank, void* out) override {
    size_t offset = 0, total = 0;
    for (int r = 0; r < size(); ++r) {
      if (r < rank_) offset += bytes_per_rank[r];
      total += bytes_per_rank[r];
    }
    {
      std::lock_guard<std::mutex> lock(shared_->mutex);
      if (shared_->buffer.size() < total) shared_->buffer.resize(total);
      if (bytes_per_rank[rank_] > 0)
        std::memcpy(shared_->buffer.data() + offset, local, bytes_per_rank[rank_]);
    }
    shared_->Wait();
    if (total > 0) std::memcpy(out, shared_->buffer.data(), total);
    shared_->Wait();  // nobody writes the next collective's blocks before everyone has read
  }
  void Barrier() override { shared_->Wait(); }

 private:
  Shared* shared_;
  int rank_;
};

}  // namespace

void RunOnThreadRanks(int size, const std::function<void(Communicator&)>& fn) {
  Shared shared;
  shared.size = size;
  std::vector<std::thread> threads;
  for (int r = 0; r < size; ++r)
    threads.emplace_back([&, r] {
      ThreadRankCommunicator comm(&shared, r);
      fn(comm);
    });
  for (auto& t : threads) t.join();
}

void RankOnlyCommunicator::AllGatherBytes(const void*, const std::vector<size_t>&, void*) {
  ADD_FAILURE() << "RankOnlyCommunicator has no collectives";
}
void RankOnlyCommunicator::Barrier() { ADD_FAILURE() << "RankOnlyCommunicator has no collectives"; }

}  // namespace umbra::testing
