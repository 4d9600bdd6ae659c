add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE umbra_sim)
target_compile_options(sim_bench PRIVATE -Wall -Wextra -Wno-unused-parameter)
# Ranks: mpirun -np P mpi_scaling_bench (docs/scaling.md); one rank without mpirun or without UMBRA_MPI.
add_executable(mpi_scaling_bench mpi_scaling_bench.cpp)
target_link_libraries(mpi_scaling_bench PRIVATE umbra_recon umbra_sim)
target_compile_options(mpi_scaling_bench PRIVATE -Wall -Wextra -Wno-unused-parameter)
