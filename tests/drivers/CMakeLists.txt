# A stand-in for PicoQuant's vendor libraries, loaded by the dlopen driver under test.
# With UMBRA_PQSTUB_SIM it serves the simulated tagger's stream (its own copy of drivers + sim, bound
# inside the module so that it cannot mix with the copies of the process that loads it).
add_library(umbra_picoquant_stub MODULE picoquant_stub.cpp)
target_link_libraries(umbra_picoquant_stub PRIVATE umbra_drivers)
target_link_options(umbra_picoquant_stub PRIVATE -Wl,--exclude-libs,ALL -Wl,-Bsymbolic)
set_target_properties(umbra_picoquant_stub PROPERTIES PREFIX "lib" OUTPUT_NAME "umbra_picoquant_stub")

umbra_add_test(drivers_test
  SOURCES
    connection_string_test.cpp
    fpga_tagger_test.cpp
    picoquant_session_test.cpp
    picoquant_tagger_test.cpp
    protocol_test.cpp
    read_until_deadline_test.cpp
    registry_test.cpp
    pty_device.cpp
    serial_galvo_session_test.cpp
    serial_galvo_test.cpp
    sim_galvo_test.cpp
    sim_tagger_test.cpp
  DEPS umbra_drivers umbra_acquisition ${CMAKE_DL_LIBS}
)
add_dependencies(drivers_test umbra_picoquant_stub)
target_compile_definitions(drivers_test PRIVATE UMBRA_PICOQUANT_STUB="$<TARGET_FILE:umbra_picoquant_stub>")
