#include "core/parallel_session.h"

#include <cstdlib>
#include <cstring>

#ifdef UMBRA_MPI
#include "core/mpi_communicator.h"
#endif

namespace umbra {

bool LaunchedByMpiLauncher() {
  // Open MPI's mpirun, MPICH / Intel MPI's Hydra and SLURM's PMI2, PMIx (srun --mpi=pmix, Open MPI 5).
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(name)) return true;
  const char* force = std::getenv("UMBRA_MPI");
  return force && std::strcmp(force, "1") == 0;
}

#ifdef UMBRA_MPI
bool MpiAvailable() { return true; }

ParallelSession::ParallelSession(int* argc, char*** argv) {
  if (!LaunchedByMpiLauncher()) return;
  world_ = StartMpi(argc, argv);
  scope_.emplace(world_.get());
}

ParallelSession::~ParallelSession() {
  if (!world_) return;
  scope_.reset();
  world_.reset();
  StopMpi();
}
#else
bool MpiAvailable() { return false; }
ParallelSession::ParallelSession(int*, char***) {}
ParallelSession::~ParallelSession() = default;
#endif

}  // namespace umbra
