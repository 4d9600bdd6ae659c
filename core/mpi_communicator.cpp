#include "core/mpi_communicator.h"

#include <mpi.h>

#include <algorithm>
#include <climits>
#include <cstdint>

namespace umbra {
namespace {

class MpiCommunicator final : public Communicator {
 public:
  explicit MpiCommunicator(MPI_Comm comm) : comm_(comm) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  void AllGatherBytes(const void* local, const std::vector<size_t>& bytes_per_rank, void* out) override {
    std::vector<size_t> offsets(size_ + 1, 0);
    for (int r = 0; r < size_; ++r) offsets[r + 1] = offsets[r] + bytes_per_rank[r];
    auto* dst = static_cast<char*>(out);
    if (offsets[size_] <= static_cast<size_t>(INT_MAX)) {
      std::vector<int> counts(size_), displs(size_);
      for (int r = 0; r < size_; ++r) {
        counts[r] = static_cast<int>(bytes_per_rank[r]);
        displs[r] = static_cast<int>(offsets[r]);
      }
      MPI_Allgatherv(local, counts[rank_], MPI_BYTE, dst, counts.data(), displs.data(), MPI_BYTE, comm_);
      return;
    }
    // Over 2 GiB in all (MPI counts are int): each rank broadcasts its block in pieces.
    constexpr size_t kPiece = size_t{1} << 30;
    std::copy_n(static_cast<const char*>(local), bytes_per_rank[rank_], dst + offsets[rank_]);
    for (int r = 0; r < size_; ++r)
      for (size_t done = 0; done < bytes_per_rank[r]; done += kPiece) {
        const int n = static_cast<int>(std::min(kPiece, bytes_per_rank[r] - done));
        MPI_Bcast(dst + offsets[r] + done, n, MPI_BYTE, r, comm_);
      }
  }

  void Barrier() override { MPI_Barrier(comm_); }

 private:
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
};

}  // namespace

std::unique_ptr<Communicator> StartMpi(int* argc, char*** argv) {
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  return std::make_unique<MpiCommunicator>(MPI_COMM_WORLD);
}

void StopMpi() { MPI_Finalize(); }

}  // namespace umbra
