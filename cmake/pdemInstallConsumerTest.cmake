# cmake -P script behind the CTest test `install_consumer`:
#
#   1. cmake --install <PDEM_BINARY_DIR> --prefix <WORK_DIR>/prefix
#   2. configure tests/install/ with only that prefix to find pdem in,
#      check that pdem came from there, build it, run it.
#
# Inputs (-D): PDEM_BINARY_DIR, PDEM_CONFIG (may be empty), PDEM_VERSION,
# CONSUMER_SOURCE_DIR, WORK_DIR, CONSUMER_GENERATOR, CONSUMER_CXX_COMPILER.

cmake_minimum_required(VERSION 3.21)

foreach(var IN ITEMS PDEM_BINARY_DIR PDEM_VERSION CONSUMER_SOURCE_DIR WORK_DIR
                     CONSUMER_GENERATOR CONSUMER_CXX_COMPILER)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "install_consumer: -D${var}=... is required")
  endif()
endforeach()

set(config "${PDEM_CONFIG}")
if(config STREQUAL "")
  set(config Release)
endif()
set(prefix "${WORK_DIR}/prefix")
set(build "${WORK_DIR}/build")

function(run_step what)
  message(STATUS "install_consumer: ${what}")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install_consumer: ${what} failed (${rc})")
  endif()
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")

run_step("install into ${prefix}"
  "${CMAKE_COMMAND}" --install "${PDEM_BINARY_DIR}" --prefix "${prefix}" --config "${config}")

if(NOT EXISTS "${prefix}/share/cmake/pdem/pdemConfig.cmake")
  message(FATAL_ERROR "install_consumer: no share/cmake/pdem/pdemConfig.cmake under ${prefix}")
endif()
if(NOT EXISTS "${prefix}/share/cmake/pdem/Findnanoflann.cmake")
  message(FATAL_ERROR "install_consumer: Findnanoflann.cmake was not installed next to pdemConfig.cmake")
endif()

# Only the scratch prefix may provide pdem: no package registry, and the
# version must match exactly (exercises pdemConfigVersion.cmake too).
run_step("configure ${CONSUMER_SOURCE_DIR}"
  "${CMAKE_COMMAND}" -S "${CONSUMER_SOURCE_DIR}" -B "${build}"
    -G "${CONSUMER_GENERATOR}"
    "-DCMAKE_CXX_COMPILER=${CONSUMER_CXX_COMPILER}"
    "-DCMAKE_BUILD_TYPE=${config}"
    "-DCMAKE_PREFIX_PATH=${prefix}"
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
    "-DPDEM_EXPECTED_VERSION=${PDEM_VERSION}"
    "-DPDEM_CONSUMER_MPI=${CONSUMER_MPI}")

file(STRINGS "${build}/CMakeCache.txt" pdem_dir_line REGEX "^pdem_DIR:")
string(REGEX REPLACE "^pdem_DIR:[A-Z]+=" "" pdem_dir "${pdem_dir_line}")
file(REAL_PATH "${prefix}" real_prefix)
if(EXISTS "${pdem_dir}")
  file(REAL_PATH "${pdem_dir}" pdem_dir)
endif()
string(FIND "${pdem_dir}/" "${real_prefix}/" at)
if(NOT at EQUAL 0)
  message(FATAL_ERROR
    "install_consumer: pdem was found in '${pdem_dir}', not in the scratch prefix '${prefix}'")
endif()

run_step("build" "${CMAKE_COMMAND}" --build "${build}" --config "${config}")

find_program(consumer_exe pdem_consumer
  PATHS "${build}" "${build}/${config}"
  NO_DEFAULT_PATH NO_CACHE)
if(NOT consumer_exe)
  message(FATAL_ERROR "install_consumer: pdem_consumer was not built in ${build}")
endif()
run_step("run ${consumer_exe}" "${consumer_exe}")

# The MPI component: one rank, started as a singleton (no mpiexec); Open MPI
# is told to accept root, as the MPI tests do.
if(CONSUMER_MPI)
  find_program(consumer_mpi_exe pdem_consumer_mpi
    PATHS "${build}" "${build}/${config}"
    NO_DEFAULT_PATH NO_CACHE)
  if(NOT consumer_mpi_exe)
    message(FATAL_ERROR "install_consumer: pdem_consumer_mpi was not built in ${build}")
  endif()
  run_step("run ${consumer_mpi_exe}" "${CMAKE_COMMAND}" -E env OMPI_ALLOW_RUN_AS_ROOT=1
    OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "${consumer_mpi_exe}")
endif()
