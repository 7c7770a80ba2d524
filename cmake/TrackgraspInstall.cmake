# `cmake --install` puts the CLI, the module libraries, their headers and a package config in
# the prefix, so that another project can `find_package(trackgrasp)` and link trackgrasp::<module>.
include(CMakePackageConfigHelpers)
get_property(modules GLOBAL PROPERTY TRACKGRASP_MODULES)
install(TARGETS ${modules} trackgrasp
        EXPORT trackgraspTargets
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT trackgraspTargets NAMESPACE trackgrasp::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/trackgrasp)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/trackgraspConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/trackgraspConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/trackgrasp)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/trackgraspConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/trackgraspConfig.cmake ${CMAKE_BINARY_DIR}/trackgraspConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/trackgrasp)
