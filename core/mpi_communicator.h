// The MPI implementation of core/communicator.h (built with UMBRA_MPI only; code outside core uses the
// Communicator interface and core/parallel_session.h, never MPI itself).
#pragma once

#include <memory>

#include "core/communicator.h"

namespace umbra {

// MPI_Init_thread (funneled: OpenMP threads never call MPI) and the world communicator.
std::unique_ptr<Communicator> StartMpi(int* argc, char*** argv);
// MPI_Finalize, after every communicator StartMpi made is gone.
void StopMpi();

}  // namespace umbra
