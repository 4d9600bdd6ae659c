umbra_add_test(sim_test
  SOURCES
    sim_test_util.cpp
    renderer_test.cpp
    gradient_test.cpp
    path_tracer_test.cpp
    sensor_simulation_test.cpp
    stationary_afterpulses_test.cpp
    photon_sampler_test.cpp
    scenes_test.cpp
    simulate_command_test.cpp
    distributed_render_test.cpp
  DEPS umbra_sim
)
