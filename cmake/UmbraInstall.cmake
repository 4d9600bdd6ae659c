# `cmake --install` places the umbra executable, the libraries, the headers and a CMake package config, so
# another project can `find_package(Umbra)` and link `Umbra::core`, `Umbra::sim`, ...
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

get_property(umbra_libs GLOBAL PROPERTY UMBRA_LIBRARIES)
install(TARGETS ${umbra_libs} umbra_fftw EXPORT UmbraTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS umbra RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS umbra_hdf5_check RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/umbra)
install(FILES ${UMBRA_MAN_PAGE} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${UMBRA_BASH_COMPLETION} DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
# Headers under a module's internal/ folders are private to the module (docs/architecture.md) and stay out.
foreach(dir core sim drivers acquisition calibration recon)
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/umbra/${dir}
          FILES_MATCHING PATTERN "*.h" PATTERN "internal" EXCLUDE)
endforeach()
install(EXPORT UmbraTargets NAMESPACE Umbra:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Umbra)
configure_package_config_file(cmake/UmbraConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/UmbraConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Umbra)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/UmbraConfigVersion.cmake
                                 COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/UmbraConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/UmbraConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Umbra)
