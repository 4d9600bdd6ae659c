# The Python module's pytest suite, run with the interpreter the module was built for. Without the module
# (or without pytest for that interpreter) the test reports itself skipped with the reason.
set(umbra_python_skip_reason "")
if(NOT UMBRA_PYTHON)
  set(umbra_python_skip_reason "the Python module is not built (UMBRA_PYTHON off: needs pybind11-dev, python3-dev, python3-numpy)")
else()
  execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import pytest" RESULT_VARIABLE umbra_pytest_rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT umbra_pytest_rc EQUAL 0)
    set(umbra_python_skip_reason "pytest is missing for ${Python3_EXECUTABLE} (python3-pytest)")
  endif()
endif()

if(umbra_python_skip_reason)
  add_test(NAME python.pytest COMMAND sh -c "echo 'skipped: ${umbra_python_skip_reason}'; exit 77")
  set_tests_properties(python.pytest PROPERTIES SKIP_RETURN_CODE 77)
else()
  add_test(NAME python.pytest
           COMMAND "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.pytest PROPERTIES
    TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;UMBRA_BIN=$<TARGET_FILE:umbra>;UMBRA_SHARED_DATA=${UMBRA_SHARED_DATA};PYTHONDONTWRITEBYTECODE=1")
endif()
