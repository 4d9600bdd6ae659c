# The `umbra` Python package: the pybind11 extension `_umbra` (one source file per area) and __init__.py,
# assembled in build/python/umbra/ so that PYTHONPATH=build/python finds it.
pybind11_add_module(_umbra MODULE NO_EXTRAS
  module.cpp
  convert.cpp
  capture.cpp
  simulate.cpp
  reconstruct.cpp
  evaluate.cpp
  ptu.cpp
  calibrate.cpp
  diagnose.cpp
)
umbra_target_options(_umbra)
target_link_libraries(_umbra PRIVATE umbra_core umbra_sim umbra_recon umbra_acquisition umbra_calibration)
set(umbra_package_dir ${PROJECT_BINARY_DIR}/python/umbra)
set_target_properties(_umbra PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${umbra_package_dir})
add_custom_command(TARGET _umbra POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/umbra/__init__.py
          ${umbra_package_dir}/__init__.py)

install(TARGETS _umbra LIBRARY DESTINATION ${UMBRA_PYTHON_INSTALL_DIR}/umbra)
install(FILES umbra/__init__.py DESTINATION ${UMBRA_PYTHON_INSTALL_DIR}/umbra)
