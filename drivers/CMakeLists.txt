# drivers: device interfaces, the connection-string registry, pure protocol code and the backends, one folder
# per backend (DESIGN.md section 1). Depends on core and sim (the simulated devices); never on acquisition.
umbra_add_library(drivers
  SOURCES
    capability.cpp
    clock.cpp
    connection_string.cpp
    device_listing.cpp
    galvo_scanner.cpp
    registry.cpp
    time_tagger.cpp
    sim/sim_galvo.cpp
    sim/sim_optical_bench.cpp
    sim/sim_tagger.cpp
    serial/dac_protocol.cpp
    serial/line_framer.cpp
    serial/optotune_protocol.cpp
    serial/read_until_deadline.cpp
    serial/serial_galvo.cpp
    serial/serial_link.cpp
    usb/fpga_tagger.cpp
    usb/fpga_tagger_protocol.cpp
    usb/usb_transport.cpp
    picoquant/picoquant_tagger.cpp
  PUBLIC_DEPS umbra_core
  PRIVATE_DEPS umbra_sim PkgConfig::SERIALPORT PkgConfig::LIBUSB ${CMAKE_DL_LIBS} Threads::Threads
)
