umbra_add_library(sim
  SOURCES
    embree_scene.cpp
    irf_kernel.cpp
    path_tracer.cpp
    render_kernel.cpp
    rng.cpp
    scenes.cpp
    sensor_response.cpp
    photon_sampler.cpp
    simulate_capture.cpp
    transient_renderer.cpp
  PUBLIC_DEPS umbra_core
  PRIVATE_DEPS embree OpenMP::OpenMP_CXX Ceres::ceres
)
# The renderer's inner loops are float SIMD code: let the compiler vectorise them fully.
# No SLP vectorisation: it merges the four scattered histogram adds into one wide load/store, and consecutive
# elements overlapping by a bin then defeat store-to-load forwarding.
set_source_files_properties(render_kernel.cpp PROPERTIES COMPILE_OPTIONS
  "-O3;-fno-math-errno;-fno-trapping-math;-fno-tree-slp-vectorize")
