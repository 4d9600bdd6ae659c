umbra_add_test(calibration_test
  SOURCES
    irf_fit_test.cpp
  DEPS umbra_calibration
)
