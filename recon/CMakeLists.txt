umbra_add_library(recon
  SOURCES
    backprojection.cpp
    evaluate.cpp
    fft.cpp
    fk.cpp
    lct.cpp
    marching_cubes.cpp
    method.cpp
    outputs.cpp
    phasor.cpp
    preprocess.cpp
    surface.cpp
    diagnose/diagnose.cpp
    diagnose/effect_fit.cpp
    diagnose/forward_model.cpp
    diagnose/locate.cpp
    diagnose/reduce_capture.cpp
    diagnose/report_files.cpp
    diagnose/sensor_effects.cpp
  PUBLIC_DEPS umbra_core
  PRIVATE_DEPS umbra_fftw umbra_sim Ceres::ceres OpenMP::OpenMP_CXX
)
