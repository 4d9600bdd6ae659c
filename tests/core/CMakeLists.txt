umbra_add_test(core_test
  SOURCES
    data_model_test.cpp
    sensor_model_test.cpp
    capture_io_test.cpp
    cli_test.cpp
    formats_test.cpp
    hostile_readers_test.cpp
    mutation_replay_test.cpp
  DEPS umbra_core HDF5::HDF5 PkgConfig::MATIO OpenEXR::OpenEXR PNG::PNG ZLIB::ZLIB
)
