# The cost of the forked HDF5 header check (core/internal/hdf5_header_check.h) against a whole read.
add_executable(hdf5_header_check_bench hdf5_header_check_bench.cpp)
target_link_libraries(hdf5_header_check_bench PRIVATE umbra_core)
target_include_directories(hdf5_header_check_bench PRIVATE ${PROJECT_SOURCE_DIR})
