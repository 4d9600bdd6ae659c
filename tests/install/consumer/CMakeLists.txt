# A separate project that uses an installed Umbra through its CMake package config.
cmake_minimum_required(VERSION 3.25)
project(UmbraConsumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(Umbra REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE Umbra::core Umbra::calibration)

# Every installed header, listed from the installed tree at configure time, compiled in one translation unit:
# a public header that includes an internal (not installed) one, or a private dependency, fails here.
if(UMBRA_INCLUDE_ROOT)
  file(GLOB_RECURSE headers RELATIVE ${UMBRA_INCLUDE_ROOT} ${UMBRA_INCLUDE_ROOT}/umbra/*.h)
  list(LENGTH headers count)
  if(count EQUAL 0)
    message(FATAL_ERROR "no headers installed under ${UMBRA_INCLUDE_ROOT}/umbra")
  endif()
  set(tu "")
  foreach(h ${headers})
    string(APPEND tu "#include \"${h}\"\n")
  endforeach()
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/all_headers.cpp "${tu}")
  add_library(all_headers OBJECT ${CMAKE_CURRENT_BINARY_DIR}/all_headers.cpp)
  target_link_libraries(all_headers PRIVATE Umbra::core Umbra::sim Umbra::drivers Umbra::acquisition
                                            Umbra::calibration Umbra::recon)
  message(STATUS "all_headers.cpp includes ${count} installed headers")
endif()
