// Processes that work on one problem together (DESIGN.md section 5: one interface, several implementations).
// The single-process LocalCommunicator is the default; core/mpi_communicator.h adds MPI (UMBRA_MPI builds).
// Code that distributes work (the renderer, `umbra batch`) asks DefaultCommunicator() which rank it is and
// how many there are, takes its share with Partition(), and combines the shares with the collectives below,
// always in rank order, so a result does not depend on the number of ranks.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace umbra {

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  bool is_root() const { return rank() == 0; }

  // Every rank passes its block (`local`, bytes_per_rank[rank()] bytes); every rank receives the blocks of
  // ranks 0, 1, ... concatenated into `out` (sum of bytes_per_rank bytes). A collective: every rank calls it.
  virtual void AllGatherBytes(const void* local, const std::vector<size_t>& bytes_per_rank, void* out) = 0;
  virtual void Barrier() = 0;
};

// One process: rank 0 of 1; the collectives copy.
class LocalCommunicator final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void AllGatherBytes(const void* local, const std::vector<size_t>& bytes_per_rank, void* out) override;
  void Barrier() override {}
};

// The communicator of the process (a LocalCommunicator unless a ParallelSession started MPI).
Communicator& DefaultCommunicator();

// Makes `comm` the process's default while it lives (e.g. a LocalCommunicator for the jobs one rank of
// `umbra batch` runs on its own); restores the previous one.
class ScopedDefaultCommunicator {
 public:
  explicit ScopedDefaultCommunicator(Communicator* comm);
  ~ScopedDefaultCommunicator();
  ScopedDefaultCommunicator(const ScopedDefaultCommunicator&) = delete;
  ScopedDefaultCommunicator& operator=(const ScopedDefaultCommunicator&) = delete;

 private:
  Communicator* previous_;
};

// Items [begin, end) of part `part` when `count` items are split into `parts` contiguous parts in order:
// the first count % parts parts get one item more. `granularity` > 1 splits whole groups of that many
// items (the last group may be short).
struct IndexRange {
  long begin = 0, end = 0;
  long size() const { return end - begin; }
};
IndexRange Partition(long count, int parts, int part, long granularity = 1);

// The ranges of every part (Partition for part = 0 .. parts-1).
std::vector<IndexRange> Partitions(long count, int parts, long granularity = 1);

// Gathers `local` (this rank's items of a Partitions() split, `ranges[rank]`) into `out` on every rank.
template <typename T>
void AllGatherRanges(Communicator& comm, std::span<const T> local, const std::vector<IndexRange>& ranges,
                     long items_per_index, std::span<T> out) {
  std::vector<size_t> bytes(ranges.size());
  for (size_t r = 0; r < ranges.size(); ++r)
    bytes[r] = static_cast<size_t>(ranges[r].size() * items_per_index) * sizeof(T);
  comm.AllGatherBytes(local.data(), bytes, out.data());
}

// The sum over ranks of `local`, added in rank order on every rank (the same value everywhere, whatever
// the message timing).
double OrderedSum(Communicator& comm, double local);

}  // namespace umbra
