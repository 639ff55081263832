# Install the headers, the component targets and a package config with a
# version file, so consumers write find_package(cpatch REQUIRED COMPONENTS pcl).
include(CMakePackageConfigHelpers)

set(CPATCH_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/cpatch")

install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/cpatch" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")

# Every component target exports into its own file so that the Config loads
# (and finds the dependencies of) only what was requested.
foreach(component ${CPATCH_EXPORTED_COMPONENTS})
  install(TARGETS cpatch_${component} EXPORT cpatch_${component}_targets
          ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}"
          LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}"
          RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
  install(EXPORT cpatch_${component}_targets NAMESPACE cpatch::
          FILE cpatch_${component}_targets.cmake DESTINATION "${CPATCH_INSTALL_CMAKEDIR}")
endforeach()

configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/cpatchConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/cpatchConfig.cmake" INSTALL_DESTINATION "${CPATCH_INSTALL_CMAKEDIR}")
write_basic_package_version_file("${PROJECT_BINARY_DIR}/cpatchConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/cpatchConfig.cmake" "${PROJECT_BINARY_DIR}/cpatchConfigVersion.cmake"
        DESTINATION "${CPATCH_INSTALL_CMAKEDIR}")
