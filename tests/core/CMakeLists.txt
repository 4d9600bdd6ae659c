umbra_add_test(core_test
  SOURCES
    data_model_test.cpp
    sensor_model_test.cpp
    tal_io_test.cpp
    zaragoza_io_test.cpp
    phasor_io_test.cpp
    lct_io_test.cpp
    galvo_io_test.cpp
    capture_bad_input_test.cpp
    capture_test_files.cpp
    exr_io_test.cpp
    hdf5_file_test.cpp
    json_io_test.cpp
    mat_file_test.cpp
    mesh_io_test.cpp
    png_io_test.cpp
    figure_test.cpp
    figure_axes_test.cpp
    volume_io_test.cpp
    json_fields_test.cpp
    little_endian_test.cpp
    thread_count_test.cpp
    communicator_test.cpp
    hostile_readers_test.cpp
    mutation_replay_test.cpp
    byte_mutations.cpp
    hdf5_fuzz_replay_test.cpp
    hdf5_header_check_test.cpp
    fuzz/hdf5_fuzz_target.cpp
  DEPS umbra_core HDF5::HDF5 PkgConfig::MATIO OpenEXR::OpenEXR PNG::PNG ZLIB::ZLIB
)
# Small files checked in for the readers (e.g. native files of an older format).
target_compile_definitions(core_test PRIVATE UMBRA_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                              UMBRA_HDF5_FUZZ_SEEDS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/seeds")

# libFuzzer run of the HDF5 readers for a bounded time (fuzz/run_hdf5_fuzzer.sh).
umbra_add_fuzz_test(core_hdf5_fuzz fuzz/run_hdf5_fuzzer.sh ${CMAKE_CURRENT_BINARY_DIR}/hdf5_fuzz 10)
