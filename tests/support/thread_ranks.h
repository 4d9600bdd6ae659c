// Ranks as threads of one process: a real Communicator (collectives meet at a barrier) for testing the
// partition and reduction logic of distributed code without MPI.
#pragma once

#include <functional>

#include "core/communicator.h"

namespace umbra::testing {

// Runs fn(comm) on `size` threads at once, each with the communicator of its rank, and waits for all.
void RunOnThreadRanks(int size, const std::function<void(Communicator&)>& fn);

// A communicator that only reports a rank (its collectives must not be called): for code that asks
// whether it is rank 0.
class RankOnlyCommunicator final : public Communicator {
 public:
  RankOnlyCommunicator(int rank, int size) : rank_(rank), size_(size) {}
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void AllGatherBytes(const void*, const std::vector<size_t>&, void*) override;
  void Barrier() override;

 private:
  int rank_, size_;
};

}  // namespace umbra::testing
