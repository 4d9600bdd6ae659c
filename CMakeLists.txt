cmake_minimum_required(VERSION 3.25)
project(Umbra VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Non-line-of-sight imaging: devices, acquisition, calibration, reconstruction")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(UMBRA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(UMBRA_BUILD_TESTS "Build the GoogleTest suites" ON)
option(UMBRA_BUILD_BENCH "Build the benchmarks" ON)
option(UMBRA_FUZZ "Build the libFuzzer targets, everything instrumented (needs clang; cmake/UmbraFuzz.cmake)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

if(UMBRA_SANITIZE)
  # float-cast-overflow is not part of GCC's "undefined" group; doubles read from files are cast to integers.
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined,float-cast-overflow)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()
if(UMBRA_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(UmbraDependencies)
include(UmbraMpi)
include(UmbraTargets)
include(UmbraPython)

# Dependencies point one way (DESIGN.md section 1): core <- sim <- drivers <- acquisition <- calibration;
# core <- recon (uses sim's renderer); tools on top.
add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(acquisition)
add_subdirectory(drivers)
add_subdirectory(calibration)
add_subdirectory(recon)
add_subdirectory(tools)
if(UMBRA_PYTHON)
  add_subdirectory(python)
endif()
if(UMBRA_FUZZ)
  include(UmbraFuzz)
endif()

if(UMBRA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(UMBRA_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(UmbraInstall)
