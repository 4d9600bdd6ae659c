umbra_add_test(tools_test
  SOURCES
    acquire_cli_test.cpp
    acquire_calibration_cli_test.cpp
    simulate_evaluate_cli_test.cpp
    hostile_paths_cli_test.cpp
    hostile_values_cli_test.cpp
    info_convert_cli_test.cpp
    cli_contract_test.cpp
    reconstruct_cli_test.cpp
    view_convention_cli_test.cpp
    batch_cli_test.cpp
  DEPS umbra_acquisition umbra_sim umbra_core HDF5::HDF5
)
