include(GoogleTest)
find_package(GTest REQUIRED)

# Where the real recordings live; tests skip with a clear message when it is absent.
set(UMBRA_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Folder of the shared real recordings")

add_library(umbra_test_support STATIC support/test_support.cpp support/thread_ranks.cpp)
target_include_directories(umbra_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(umbra_test_support PUBLIC umbra_core GTest::gtest Threads::Threads)

add_library(umbra_test_main STATIC support/test_main.cpp)
target_link_libraries(umbra_test_main PUBLIC GTest::gtest)
target_compile_definitions(umbra_test_main PRIVATE UMBRA_DEFAULT_BIN="$<TARGET_FILE:umbra>"
                                                   UMBRA_DEFAULT_SHARED_DATA="${UMBRA_SHARED_DATA}")

# umbra_add_fuzz_test(NAME SCRIPT ARGS...): a libFuzzer run for a bounded time (label fuzz). The default
# build uses g++, so SCRIPT builds its fuzzer in a clang++ build of the project (tests/acquisition/fuzz/
# build_fuzzer.sh), one for all the fuzz tests, which take turns in it; added when clang++ is installed
# (the script's exit code 77, no clang, marks the test skipped).
find_program(UMBRA_CLANGXX NAMES clang++ clang++-14)
function(umbra_add_fuzz_test name script)
  if(UMBRA_CLANGXX)
    add_test(NAME ${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${script} ${PROJECT_SOURCE_DIR} ${ARGN})
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900 LABELS fuzz
                         RESOURCE_LOCK umbra_fuzz_build
                         ENVIRONMENT UMBRA_FUZZ_BUILD=${PROJECT_BINARY_DIR}/fuzz-build)
  endif()
endfunction()

# One test binary per module (tests/<module>/*_test.cpp).
foreach(module core sim drivers acquisition calibration recon tools install python mpi)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
