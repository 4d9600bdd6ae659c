add_executable(umbra
  main.cpp
  summary.cpp
  progress.cpp
  cmd_info.cpp
  cmd_convert.cpp
  cmd_simulate.cpp
  cmd_reconstruct.cpp
  cmd_evaluate.cpp
  cmd_devices.cpp
  cmd_acquire.cpp
  calibrated_capture.cpp
  cmd_calibrate.cpp
  cmd_diagnose.cpp
  batch_manifest.cpp
  cmd_batch.cpp
)
target_include_directories(umbra PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(umbra PRIVATE -Wall -Wextra -Wno-unused-parameter)
target_link_libraries(umbra PRIVATE umbra_core CLI11::CLI11
  $<TARGET_NAME_IF_EXISTS:umbra_sim>
  $<TARGET_NAME_IF_EXISTS:umbra_acquisition>
  $<TARGET_NAME_IF_EXISTS:umbra_drivers>
  $<TARGET_NAME_IF_EXISTS:umbra_calibration>
  $<TARGET_NAME_IF_EXISTS:umbra_recon>)
