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

# libFuzzer run of the PTU/PHU readers and the record decoder, for a bounded time. The default build uses
# g++, so the test builds the fuzzer itself with clang++ (fuzz/run_ptu_fuzzer.sh) when clang++ is
# installed; exit code 77 (no clang) marks the test skipped.
find_program(UMBRA_CLANGXX NAMES clang++ clang++-14)
if(UMBRA_CLANGXX)
  add_test(NAME acquisition_ptu_fuzz
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_ptu_fuzzer.sh ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/ptu_fuzz 10 ${UMBRA_SHARED_DATA})
  set_tests_properties(acquisition_ptu_fuzz PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900 LABELS fuzz
                       ENVIRONMENT UMBRA_VERSION=${PROJECT_VERSION})
  # The same for the mesh, sensor model, scan plan and .mat layout readers (issue 18).
  add_test(NAME acquisition_readers_fuzz
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_readers_fuzzer.sh ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/readers_fuzz 10)
  set_tests_properties(acquisition_readers_fuzz PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900 LABELS fuzz
                       ENVIRONMENT UMBRA_VERSION=${PROJECT_VERSION})
endif()

# -DUMBRA_FUZZ=ON with CMAKE_CXX_COMPILER=clang++: the same fuzzer as a CMake target (ptu_fuzzer).
option(UMBRA_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
if(UMBRA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "UMBRA_FUZZ needs clang++ (CMAKE_CXX_COMPILER=clang++)")
  endif()
  add_executable(ptu_fuzzer fuzz/ptu_fuzzer.cpp fuzz/ptu_fuzz_target.cpp)
  target_include_directories(ptu_fuzzer PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(ptu_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(ptu_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(ptu_fuzzer PRIVATE umbra_acquisition)
endif()

# The acquisition session (journal, resume, faults) on the simulated devices.
target_sources(acquisition_test PRIVATE point_journal_test.cpp scan_session_test.cpp)
