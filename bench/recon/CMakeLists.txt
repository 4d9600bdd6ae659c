add_executable(recon_bench recon_bench.cpp)
target_link_libraries(recon_bench PRIVATE umbra_recon umbra_sim OpenMP::OpenMP_CXX)
target_compile_definitions(recon_bench PRIVATE UMBRA_DEFAULT_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
