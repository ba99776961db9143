# Install rules and the CMake package for pdem::pdem.
#
#   <prefix>/include/pdem/...                      the headers
#   <prefix>/share/cmake/pdem/pdemConfig.cmake     find_package(pdem CONFIG)
#   <prefix>/share/cmake/pdem/pdemConfigVersion.cmake
#   <prefix>/share/cmake/pdem/pdemTargets.cmake    pdem::pdem
#   <prefix>/share/cmake/pdem/pdemMpiTargets.cmake pdem::mpi (component "mpi",
#                                                  when built with an MPI)
#   <prefix>/share/cmake/pdem/Findnanoflann.cmake  for find_dependency(nanoflann)
#
# share/, not lib/: the package is architecture-independent (header-only).

include(CMakePackageConfigHelpers)

set(PDEM_INSTALL_CMAKEDIR "${CMAKE_INSTALL_DATADIR}/cmake/pdem"
  CACHE STRING "Where to install pdem's CMake package files, relative to the prefix")
mark_as_advanced(PDEM_INSTALL_CMAKEDIR)

install(TARGETS pdem EXPORT pdemTargets)
install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/"
  DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(EXPORT pdemTargets
  NAMESPACE pdem::
  DESTINATION "${PDEM_INSTALL_CMAKEDIR}")
# The MPI layer, its own export set: find_package(pdem COMPONENTS mpi) loads
# it (and finds MPI); a serial user never needs an MPI.
if(TARGET pdem_mpi)
  set_target_properties(pdem_mpi PROPERTIES EXPORT_NAME mpi)
  install(TARGETS pdem_mpi EXPORT pdemMpiTargets)
  install(EXPORT pdemMpiTargets
    NAMESPACE pdem::
    DESTINATION "${PDEM_INSTALL_CMAKEDIR}")
endif()

configure_package_config_file(
  "${PROJECT_SOURCE_DIR}/cmake/pdemConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/pdemConfig.cmake"
  INSTALL_DESTINATION "${PDEM_INSTALL_CMAKEDIR}")
# 0.x: a minor bump may break the API, so only the same 0.MINOR is compatible.
write_basic_package_version_file(
  "${PROJECT_BINARY_DIR}/pdemConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}"
  COMPATIBILITY SameMinorVersion
  ARCH_INDEPENDENT)

install(FILES
  "${PROJECT_BINARY_DIR}/pdemConfig.cmake"
  "${PROJECT_BINARY_DIR}/pdemConfigVersion.cmake"
  "${PROJECT_SOURCE_DIR}/cmake/Findnanoflann.cmake"
  DESTINATION "${PDEM_INSTALL_CMAKEDIR}")
