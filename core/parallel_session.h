// The process's place in a parallel run. A ParallelSession in main() starts MPI when the process was
// launched by an MPI launcher (mpirun / mpiexec of Open MPI or MPICH, SLURM's srun with PMI or PMIx, or
// UMBRA_MPI=1 in the environment) in a build with UMBRA_MPI, makes the world communicator the default
// (core/communicator.h) and ends MPI when it goes out of scope. Otherwise the process runs alone.
#pragma once

#include <memory>
#include <optional>

#include "core/communicator.h"

namespace umbra {

// True when the environment says an MPI launcher started this process.
bool LaunchedByMpiLauncher();

// Whether this build can use MPI (UMBRA_MPI).
bool MpiAvailable();

class ParallelSession {
 public:
  ParallelSession(int* argc, char*** argv);
  ~ParallelSession();
  ParallelSession(const ParallelSession&) = delete;
  ParallelSession& operator=(const ParallelSession&) = delete;

  Communicator& world() { return world_ ? *world_ : DefaultCommunicator(); }
  bool mpi() const { return world_ != nullptr; }

 private:
  std::unique_ptr<Communicator> world_;
  std::optional<ScopedDefaultCommunicator> scope_;
};

}  // namespace umbra
