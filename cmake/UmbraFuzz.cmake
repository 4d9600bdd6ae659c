# -DUMBRA_FUZZ=ON (with CMAKE_CXX_COMPILER=clang++): the libFuzzer targets, linked against clang-built static
# libraries of the project's own source lists, so a new source file never leaves a fuzzer's list behind.
# Everything in such a build is compiled with -fsanitize=fuzzer-no-link,address,undefined (top-level
# CMakeLists.txt); the fuzz tests' scripts configure one and build only the fuzzer they run
# (tests/acquisition/fuzz/build_fuzzer.sh).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "UMBRA_FUZZ needs clang++ (CMAKE_CXX_COMPILER=clang++)")
endif()

# The acquisition readers without the session (point_journal, scan_session), which would pull in the drivers
# and the renderer: the same sources umbra_acquisition is made of, as a library on core alone. The linker
# takes from it only the objects a fuzzer calls.
get_target_property(umbra_acquisition_sources umbra_acquisition SOURCES)
list(FILTER umbra_acquisition_sources EXCLUDE REGEX "(point_journal|scan_session)\\.cpp$")
list(TRANSFORM umbra_acquisition_sources PREPEND ${PROJECT_SOURCE_DIR}/acquisition/)
add_library(umbra_acquisition_readers STATIC ${umbra_acquisition_sources})
target_link_libraries(umbra_acquisition_readers PUBLIC umbra_core PRIVATE ZLIB::ZLIB)

function(umbra_add_fuzzer name library)
  add_executable(${name} ${ARGN})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${library})
endfunction()

set(fuzz_dir ${PROJECT_SOURCE_DIR}/tests)
umbra_add_fuzzer(hdf5_fuzzer umbra_core ${fuzz_dir}/core/fuzz/hdf5_fuzzer.cpp ${fuzz_dir}/core/fuzz/hdf5_fuzz_target.cpp)
umbra_add_fuzzer(ptu_fuzzer umbra_acquisition_readers ${fuzz_dir}/acquisition/fuzz/ptu_fuzzer.cpp
                 ${fuzz_dir}/acquisition/fuzz/ptu_fuzz_target.cpp)
umbra_add_fuzzer(readers_fuzzer umbra_acquisition_readers ${fuzz_dir}/acquisition/fuzz/readers_fuzzer.cpp
                 ${fuzz_dir}/acquisition/fuzz/readers_fuzz_target.cpp)
