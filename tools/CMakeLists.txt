add_executable(umbra
  main.cpp
  cli_docs.cpp
  summary.cpp
  overwrite_policy.cpp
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
umbra_target_options(umbra)
target_link_libraries(umbra PRIVATE umbra_core CLI11::CLI11
  $<TARGET_NAME_IF_EXISTS:umbra_sim>
  $<TARGET_NAME_IF_EXISTS:umbra_acquisition>
  $<TARGET_NAME_IF_EXISTS:umbra_drivers>
  $<TARGET_NAME_IF_EXISTS:umbra_calibration>
  $<TARGET_NAME_IF_EXISTS:umbra_recon>)

# The man page and the bash completion, generated from the CLI's own definition (tools/cli_docs.h) after
# every link, so they always list what this build accepts; installed by cmake/UmbraInstall.cmake.
set(UMBRA_MAN_PAGE ${PROJECT_BINARY_DIR}/share/man/man1/umbra.1 PARENT_SCOPE)
set(UMBRA_BASH_COMPLETION ${PROJECT_BINARY_DIR}/share/bash-completion/completions/umbra PARENT_SCOPE)
add_custom_command(TARGET umbra POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/share/man/man1
          ${PROJECT_BINARY_DIR}/share/bash-completion/completions
  COMMAND $<TARGET_FILE:umbra> --man > ${PROJECT_BINARY_DIR}/share/man/man1/umbra.1
  COMMAND $<TARGET_FILE:umbra> --completion bash > ${PROJECT_BINARY_DIR}/share/bash-completion/completions/umbra
  COMMENT "Writing the umbra man page and bash completion")
