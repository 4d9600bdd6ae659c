umbra_add_test(core_test
  SOURCES
    data_model_test.cpp
    sensor_model_test.cpp
    capture_io_test.cpp
    cli_test.cpp
    exr_io_test.cpp
    hdf5_file_test.cpp
    json_io_test.cpp
    mat_file_test.cpp
    mesh_io_test.cpp
    png_io_test.cpp
    volume_io_test.cpp
    json_fields_test.cpp
    little_endian_test.cpp
    thread_count_test.cpp
  DEPS umbra_core HDF5::HDF5 PkgConfig::MATIO OpenEXR::OpenEXR PNG::PNG
)
