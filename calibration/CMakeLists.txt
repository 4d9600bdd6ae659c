umbra_add_library(calibration SOURCES irf_fit.cpp PUBLIC_DEPS umbra_core PRIVATE_DEPS Ceres::ceres)
