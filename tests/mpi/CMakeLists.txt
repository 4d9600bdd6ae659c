# MPI tests (issue 17), built with UMBRA_MPI only: mpi_test runs under `mpirun -np 2` (render, gradient and
# synthesis objective identical to one process); mpi_cli_test launches `mpirun -np 2 umbra ...` itself
# (simulate and batch across two ranks). OMP_NUM_THREADS=1: two ranks share this machine's cores.
if(NOT UMBRA_MPI OR NOT UMBRA_MPIEXEC)
  return()
endif()
set(UMBRA_MPI_FLAGS -np 2 --oversubscribe --allow-run-as-root)

add_executable(mpi_test mpi_test.cpp)
target_link_libraries(mpi_test PRIVATE umbra_recon umbra_sim umbra_test_support GTest::gtest)
target_compile_options(mpi_test PRIVATE -Wall -Wextra -Wno-unused-parameter)
add_test(NAME mpi_test COMMAND ${UMBRA_MPIEXEC} ${UMBRA_MPI_FLAGS} $<TARGET_FILE:mpi_test>)
set_tests_properties(mpi_test PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1" TIMEOUT 300)

umbra_add_test(mpi_cli_test SOURCES mpi_cli_test.cpp DEPS umbra_core)
string(REPLACE ";" " " UMBRA_MPI_LAUNCH "${UMBRA_MPIEXEC};${UMBRA_MPI_FLAGS}")
target_compile_definitions(mpi_cli_test PRIVATE UMBRA_MPI_LAUNCH="${UMBRA_MPI_LAUNCH}")
