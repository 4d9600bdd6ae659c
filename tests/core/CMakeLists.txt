umbra_add_test(core_test
  SOURCES
    data_model_test.cpp
    sensor_model_test.cpp
  DEPS umbra_core
)
