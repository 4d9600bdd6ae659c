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
    time_profile.cpp
  PUBLIC_DEPS umbra_core
  PRIVATE_DEPS umbra_fftw umbra_sim OpenMP::OpenMP_CXX
)
