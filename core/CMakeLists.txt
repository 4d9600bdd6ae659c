umbra_add_library(core
  SOURCES
    atomic_file.cpp
    capture.cpp
    mesh.cpp
    scan_geometry.cpp
    sensor_model.cpp
    status.cpp
    time_axis.cpp
    volume.cpp
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt
)
