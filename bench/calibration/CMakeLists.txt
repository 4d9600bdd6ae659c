add_executable(calibration_eval calibration_eval.cpp)
target_link_libraries(calibration_eval PRIVATE umbra_calibration umbra_sim)
target_compile_options(calibration_eval PRIVATE -Wall -Wextra -Wno-unused-parameter)
