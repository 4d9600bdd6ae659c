# The Python module (python/): built when pybind11 and a Python 3 with numpy are found (UMBRA_PYTHON).
# The interpreter is chosen explicitly: UMBRA_PYTHON_EXECUTABLE when given, else the first of
# /usr/bin/python3 (Debian's, which owns python3-numpy, pybind11-dev and python3-pytest) and the python3 on
# PATH that imports numpy. Everything (headers, the module suffix, the tests) then uses that one interpreter.
set(UMBRA_PYTHON_EXECUTABLE "" CACHE FILEPATH "Python 3 interpreter the module is built for (empty: detect)")

function(umbra_find_python out)
  set(candidates ${UMBRA_PYTHON_EXECUTABLE})
  if(NOT candidates)
    find_program(UMBRA_PATH_PYTHON3 python3)
    set(candidates /usr/bin/python3 ${UMBRA_PATH_PYTHON3})
  endif()
  foreach(py ${candidates})
    if(EXISTS "${py}")
      execute_process(COMMAND "${py}" -c "import numpy" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
      if(rc EQUAL 0)
        set(${out} "${py}" PARENT_SCOPE)
        return()
      endif()
    endif()
  endforeach()
  set(${out} "" PARENT_SCOPE)
endfunction()

set(UMBRA_PYTHON_FOUND OFF)
umbra_find_python(umbra_python)
if(umbra_python)
  set(Python3_EXECUTABLE "${umbra_python}")
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 2.10 CONFIG QUIET)
    if(pybind11_FOUND)
      set(UMBRA_PYTHON_FOUND ON)
    endif()
  endif()
endif()
# Off under the sanitizers: an ASan-built extension does not load into an interpreter built without them.
set(umbra_python_default ${UMBRA_PYTHON_FOUND})
if(UMBRA_SANITIZE)
  set(umbra_python_default OFF)
endif()
option(UMBRA_PYTHON "Build the Python module (pybind11, numpy)" ${umbra_python_default})
if(UMBRA_PYTHON AND NOT UMBRA_PYTHON_FOUND)
  message(FATAL_ERROR "UMBRA_PYTHON: needs pybind11-dev, python3-dev and python3-numpy "
                      "(scripts/install-deps.sh), or UMBRA_PYTHON_EXECUTABLE naming a Python 3 with numpy")
endif()
if(UMBRA_PYTHON)
  message(STATUS "Python module: ${Python3_EXECUTABLE} (Python ${Python3_VERSION}, pybind11 ${pybind11_VERSION})")
elseif(UMBRA_PYTHON_FOUND)
  message(STATUS "Python module: not built (UMBRA_PYTHON=OFF)")
else()
  message(STATUS "Python module: not built (needs pybind11-dev, python3-dev, python3-numpy)")
endif()

# Where `cmake --install` puts the package, relative to the prefix: the directory the chosen interpreter
# searches for that prefix (Debian: lib/python3.X/dist-packages, on sys.path for /usr and /usr/local).
if(UMBRA_PYTHON)
  execute_process(
    COMMAND "${Python3_EXECUTABLE}" -c
            "import os, sys, sysconfig\nif 'deb_system' in sysconfig.get_scheme_names():\n    print('lib/python%d.%d/dist-packages' % sys.version_info[:2])\nelse:\n    print(os.path.relpath(sysconfig.get_path('platlib', 'posix_prefix', vars={'base': '/', 'platbase': '/'}), '/'))"
    OUTPUT_VARIABLE umbra_python_site OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(UMBRA_PYTHON_INSTALL_DIR "${umbra_python_site}" CACHE PATH
      "Where the umbra Python package is installed, relative to the install prefix")
endif()
