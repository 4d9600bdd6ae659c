add_executable(drivers_sim_tagger_bench sim_tagger_bench.cpp)
target_link_libraries(drivers_sim_tagger_bench PRIVATE umbra_drivers)
# Simulated tagger -> T3Histogrammer, end to end on one core (issue 6: >= 5e7 photons/s).
add_executable(drivers_e2e_bench drivers_e2e_bench.cpp)
target_link_libraries(drivers_e2e_bench PRIVATE umbra_acquisition umbra_drivers)
