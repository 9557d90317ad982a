# Install rules: bin/pdsgen, the man page, the licence (share/doc/pdsgen/LICENSE), the core
# library with its public headers, and a package config so that another project can
# find_package(pdsgen) and link pdsgen::core.
# The I/O and CLI libraries are internal to the tool and are not installed.
include(CMakePackageConfigHelpers)

set(PDSGEN_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/pdsgen)

install(TARGETS pdsgen RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Where pdsgen looks for it, relative to itself (src/CMakeLists.txt).
install(TARGETS pdsgen_image LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/pdsgen)
install(FILES ${PROJECT_SOURCE_DIR}/man/pdsgen.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
# pdsgen_flags travels with the export because a static pdsgen_core names it as a link-only
# dependency; it adds nothing to a consumer's compile line, and to its link line only the
# sanitizer runtime of a -DPDSGEN_SANITIZE=ON build (cmake/pdsgen_sanitizers.cmake).
install(TARGETS pdsgen_core pdsgen_flags EXPORT pdsgenTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/include/pdsgen
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(FILES ${PROJECT_BINARY_DIR}/include/pdsgen/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pdsgen)
install(EXPORT pdsgenTargets NAMESPACE pdsgen:: DESTINATION ${PDSGEN_INSTALL_CMAKEDIR})

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/pdsgenConfig.cmake.in
  ${PROJECT_BINARY_DIR}/pdsgenConfig.cmake INSTALL_DESTINATION ${PDSGEN_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/pdsgenConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/pdsgenConfig.cmake ${PROJECT_BINARY_DIR}/pdsgenConfigVersion.cmake
        DESTINATION ${PDSGEN_INSTALL_CMAKEDIR})
