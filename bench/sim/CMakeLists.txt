add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE umbra_sim)
target_compile_options(sim_bench PRIVATE -Wall -Wextra -Wno-unused-parameter)
