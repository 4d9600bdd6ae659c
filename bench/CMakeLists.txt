# Benchmarks print throughput and ratios; docs/benchmarks.md lists the commands and the figures.
foreach(module core sim acquisition drivers recon calibration)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
