// The thread count of every parallel loop (renderer, path tracer, sensor simulation, reconstructions):
// what the options ask for, or all OpenMP offers.
#pragma once

namespace umbra {

// `requested` when > 0, else omp_get_max_threads() (OMP_NUM_THREADS or the cores).
int ResolveThreadCount(int requested);

}  // namespace umbra
