# umbra_target_options(TARGET): what every target of the project compiles with: includes from the source
# root ("core/capture.h") and the warnings.
function(umbra_target_options target)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-unused-parameter)
endfunction()

# umbra_add_library(NAME SOURCES ... DEPS ...): one library target per design folder, exported as Umbra::NAME.
function(umbra_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(umbra_${name} ${ARG_SOURCES})
  add_library(Umbra::${name} ALIAS umbra_${name})
  set_target_properties(umbra_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME umbra_${name})
  target_include_directories(umbra_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:include/umbra>
    $<INSTALL_INTERFACE:include>)
  target_compile_options(umbra_${name} PRIVATE -Wall -Wextra -Wno-unused-parameter)
  target_link_libraries(umbra_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  set_property(GLOBAL APPEND PROPERTY UMBRA_LIBRARIES umbra_${name})
endfunction()

# umbra_add_test(NAME SOURCES ... DEPS ...): one GoogleTest binary, tests discovered for ctest.
# Tests find the real recordings through UMBRA_SHARED_DATA (../shared/data next to the checkout) and the
# CLI through UMBRA_BIN; both default to the compiled-in paths (tests/support/test_main.cpp).
function(umbra_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} umbra_test_support umbra_test_main GTest::gmock)
  umbra_target_options(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()
