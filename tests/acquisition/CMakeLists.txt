umbra_add_test(acquisition_test
  SOURCES
    tttr_codec_test.cpp
    ptu_header_test.cpp
    ptu_file_test.cpp
    histogrammer_test.cpp
    scan_plan_test.cpp
    fuzz_replay_test.cpp
    cli_ptu_test.cpp
    fuzz/ptu_fuzz_target.cpp
    readers_replay_test.cpp
    fuzz/readers_fuzz_target.cpp
  DEPS umbra_acquisition
)
target_compile_definitions(acquisition_test PRIVATE UMBRA_FUZZ_SEEDS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/seeds")

# libFuzzer runs of the PTU/PHU readers and the record decoder, and of the mesh, sensor model, scan plan and
# .mat layout readers (issue 18), for a bounded time.
umbra_add_fuzz_test(acquisition_ptu_fuzz fuzz/run_ptu_fuzzer.sh ${CMAKE_CURRENT_BINARY_DIR}/ptu_fuzz 10
                    ${UMBRA_SHARED_DATA})
umbra_add_fuzz_test(acquisition_readers_fuzz fuzz/run_readers_fuzzer.sh ${CMAKE_CURRENT_BINARY_DIR}/readers_fuzz 10)

# The acquisition session (journal, resume, faults) on the simulated devices.
target_sources(acquisition_test PRIVATE point_journal_test.cpp scan_session_test.cpp)
