umbra_add_test(calibration_test
  SOURCES
    afterpulse_tail_fit_test.cpp
    calibrate_galvo_test.cpp
    calibrate_test.cpp
    galvo_fit_test.cpp
    irf_fit_test.cpp
    inter_arrival_fit_test.cpp
  DEPS umbra_calibration umbra_acquisition umbra_sim
)
