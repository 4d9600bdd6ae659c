# Decode + histogram throughput (records/s, one core, file in the page cache) against memcpy.
add_executable(histogram_bench histogram_bench.cpp)
target_link_libraries(histogram_bench PRIVATE umbra_acquisition)
target_compile_options(histogram_bench PRIVATE -Wall -Wextra -Wno-unused-parameter)
