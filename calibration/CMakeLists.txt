umbra_add_library(calibration
  SOURCES
    inter_arrival_fit.cpp
    irf_fit.cpp
  PUBLIC_DEPS umbra_core
  PRIVATE_DEPS Ceres::ceres
)
