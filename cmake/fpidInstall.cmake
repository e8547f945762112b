# `cmake --install` rules for the C++ library: headers, libfpid.a and the CMake package fpid::fpid.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(_fpid_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/fpid)
install(TARGETS fpid EXPORT fpidTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY cpp/include/fpid DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT fpidTargets NAMESPACE fpid:: DESTINATION ${_fpid_cmake_dir})

configure_package_config_file(cmake/fpidConfig.cmake.in ${PROJECT_BINARY_DIR}/fpidConfig.cmake
  INSTALL_DESTINATION ${_fpid_cmake_dir})
# 0.x: a minor release may break the API, so only the same minor version satisfies a request.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/fpidConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/fpidConfig.cmake ${PROJECT_BINARY_DIR}/fpidConfigVersion.cmake
  DESTINATION ${_fpid_cmake_dir})
