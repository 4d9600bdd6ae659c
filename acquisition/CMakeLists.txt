# acquisition: PTU/PHU files, scan plans, streaming histogramming (the TTTR record codecs are in core/tttr).
umbra_add_library(acquisition
  SOURCES
    file_byte_source.cpp
    phu_file.cpp
    point_options.cpp
    ptu_capture.cpp
    ptu_file.cpp
    ptu_header.cpp
    ptu_stats.cpp
    scan_plan.cpp
    stream_histogrammer.cpp
    t2_histogrammer.cpp
    t3_histogrammer.cpp
  PUBLIC_DEPS umbra_core
)

# The acquisition session (scan plan on devices, journal, resume, faults) sits on the drivers.
target_sources(umbra_acquisition PRIVATE point_journal.cpp scan_session.cpp)
target_link_libraries(umbra_acquisition PUBLIC umbra_drivers PRIVATE ZLIB::ZLIB)
