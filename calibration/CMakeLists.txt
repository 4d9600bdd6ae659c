umbra_add_library(calibration
  SOURCES
    afterpulse_tail_fit.cpp
    calibrate.cpp
    fit_plot.cpp
    galvo_fit.cpp
    galvo_recording.cpp
    inter_arrival_fit.cpp
    irf_fit.cpp
    recordings.cpp
  PUBLIC_DEPS umbra_core
  PRIVATE_DEPS umbra_acquisition Ceres::ceres
)
