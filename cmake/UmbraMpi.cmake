# MPI (issue 17): optional. UMBRA_MPI defaults to ON when an MPI C++ library is found (Debian:
# libopenmpi-dev + openmpi-bin, scripts/install-deps.sh); the single-process build and its tests need none.
find_package(MPI COMPONENTS CXX QUIET)
option(UMBRA_MPI "Run rendering, synthesis and batch across MPI ranks" ${MPI_CXX_FOUND})
if(UMBRA_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "UMBRA_MPI=ON but no MPI C++ library was found (install libopenmpi-dev)")
endif()
if(UMBRA_MPI)
  find_program(UMBRA_MPIEXEC NAMES mpirun mpiexec HINTS ${MPIEXEC_EXECUTABLE} REQUIRED)
  message(STATUS "Umbra: MPI enabled; the MPI tests launch ${UMBRA_MPIEXEC}")
endif()
