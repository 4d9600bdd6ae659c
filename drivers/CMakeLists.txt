# drivers: device interfaces, the connection-string registry, pure protocol code and the backends
# (DESIGN.md section 1). Depends on core and sim (the simulated devices); never on acquisition.
umbra_add_library(drivers
  SOURCES
    capability.cpp
    clock.cpp
    connection_string.cpp
    dac_protocol.cpp
    device_listing.cpp
    fpga_tagger.cpp
    fpga_tagger_protocol.cpp
    galvo_scanner.cpp
    line_framer.cpp
    optotune_protocol.cpp
    picoquant_tagger.cpp
    registry.cpp
    serial_galvo.cpp
    serial_link.cpp
    sim_bench.cpp
    sim_galvo.cpp
    sim_tagger.cpp
    time_tagger.cpp
    usb_transport.cpp
  PUBLIC_DEPS umbra_core
  PRIVATE_DEPS umbra_sim PkgConfig::SERIALPORT PkgConfig::LIBUSB ${CMAKE_DL_LIBS} Threads::Threads
)
