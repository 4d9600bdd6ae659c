set(recon_test_sources
  preprocess_test.cpp fft_test.cpp method_operators_test.cpp surface_test.cpp evaluate_test.cpp
  outputs_test.cpp marching_cubes_test.cpp)
set(recon_test_deps umbra_recon)
# The end-to-end tests render their captures with the simulator (one copy of the physics).
if(TARGET umbra_sim)
  list(APPEND recon_test_sources methods_test.cpp defaults_test.cpp pile_up_test.cpp
       synthesis_test.cpp rim_pruning_test.cpp sensor_estimate_test.cpp)
  list(APPEND recon_test_deps umbra_sim)
endif()
umbra_add_test(recon_test SOURCES ${recon_test_sources} DEPS ${recon_test_deps})
# The mismatch diagnosis (recon/diagnose) on recordings with concealed effects.
if(TARGET umbra_sim)
  umbra_add_test(recon_diagnose_test SOURCES diagnose_test.cpp diagnose_cli_test.cpp reduce_capture_test.cpp concealed_capture.cpp DEPS umbra_recon umbra_sim)
  # The effect variants for real captures (tail fraction, per-point offset, similarity, albedo nuisance).
  umbra_add_test(recon_diagnose_variants_test SOURCES diagnose_variants_test.cpp concealed_capture.cpp DEPS umbra_recon umbra_sim)
endif()
