# TTTR record codecs (core/tttr/, issue 5): the bit layouts of PicoQuant's record types, decode/encode,
# overflow, marker and sync handling. Pure code with no I/O, kept in core because the drivers library
# (below acquisition) needs it for the simulated and USB time taggers.
set(UMBRA_CORE_TTTR_SOURCES
  tttr/record_format.cpp
  tttr/record_codec.cpp
  tttr/event_codec.cpp
)

umbra_add_library(core
  SOURCES
    atomic_file.cpp
    capture.cpp
    capture_io.cpp
    capture_summary.cpp
    communicator.cpp
    exr_io.cpp
    file_head.cpp
    figure.cpp
    figure_axes.cpp
    wall_pictures.cpp
    file_paths.cpp
    galvo_io.cpp
    hdf5_file.cpp
    hdf5_header_check.cpp
    hdf5_header_read.cpp
    image.cpp
    json_fields.cpp
    json_io.cpp
    lct_io.cpp
    mat_file.cpp
    mat_v5_layout.cpp
    mesh.cpp
    mesh_io.cpp
    parallel_session.cpp
    phasor_io.cpp
    png_io.cpp
    scan_geometry.cpp
    sensor_model.cpp
    status.cpp
    tal_io.cpp
    tal_layout.cpp
    umbra_legacy_io.cpp
    umbra_metadata.cpp
    thread_count.cpp
    time_axis.cpp
    version.cpp
    volume.cpp
    volume_io.cpp
    zaragoza_io.cpp
    ${UMBRA_CORE_TTTR_SOURCES}
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt
  PRIVATE_DEPS HDF5::HDF5 PkgConfig::MATIO OpenEXR::OpenEXR PNG::PNG PkgConfig::CAIRO ZLIB::ZLIB OpenMP::OpenMP_CXX
)
# The version string exists once: project(VERSION) in the top CMakeLists.txt.
set_source_files_properties(version.cpp PROPERTIES COMPILE_DEFINITIONS UMBRA_VERSION="${PROJECT_VERSION}")
# The HDF5 header check's child (core/internal/hdf5_header_check.h): a small executable the readers start
# with posix_spawn, found in the build tree, else at its installed path (a forked child where neither is).
include(GNUInstallDirs)
add_executable(umbra_hdf5_check hdf5_header_checker.cpp hdf5_header_read.cpp)
set_target_properties(umbra_hdf5_check PROPERTIES OUTPUT_NAME umbra-hdf5-check)
umbra_target_options(umbra_hdf5_check)
target_link_libraries(umbra_hdf5_check PRIVATE HDF5::HDF5)
add_dependencies(umbra_core umbra_hdf5_check)
set(UMBRA_HDF5_CHECKER_INSTALLED "${CMAKE_INSTALL_FULL_LIBEXECDIR}/umbra/umbra-hdf5-check")
set_source_files_properties(hdf5_header_check.cpp PROPERTIES COMPILE_DEFINITIONS
  "UMBRA_HDF5_CHECKER_INSTALLED=\"${UMBRA_HDF5_CHECKER_INSTALLED}\";UMBRA_HDF5_CHECKER_BUILT=\"$<TARGET_FILE:umbra_hdf5_check>\"")
# MPI (cmake/UmbraMpi.cmake): only core/mpi_communicator.cpp and the session that starts it see MPI.
if(UMBRA_MPI)
  target_sources(umbra_core PRIVATE mpi_communicator.cpp)
  target_link_libraries(umbra_core PRIVATE MPI::MPI_CXX)
  set_source_files_properties(parallel_session.cpp PROPERTIES COMPILE_DEFINITIONS UMBRA_MPI)
endif()
