# A separate project that uses an installed Umbra through its CMake package config.
cmake_minimum_required(VERSION 3.25)
project(UmbraConsumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(Umbra REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE Umbra::core Umbra::calibration)
