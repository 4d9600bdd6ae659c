# The consumer links the installed static libraries without the sanitizer runtime, so the check runs in the
# normal build only.
if(NOT UMBRA_SANITIZE)
  add_test(NAME install.FindPackageConsumer
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR}
                   "$<$<BOOL:${UMBRA_PYTHON}>:${Python3_EXECUTABLE}>" "${UMBRA_PYTHON_INSTALL_DIR}")
  set_tests_properties(install.FindPackageConsumer PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
endif()
