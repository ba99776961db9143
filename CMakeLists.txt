# pdem — header-only C++20 library for coupled peridynamics + DEM fracture.
#
#   cmake -S . -B build                      # Release by default
#   cmake --build build -j2
#   ctest --test-dir build --output-on-failure -j2
#
# Options (all PDEM_*):
#   PDEM_BUILD_TESTS     doctest executables + install_consumer   (ON when top-level)
#   PDEM_BUILD_EXAMPLES  examples/*.cpp and examples/<name>/main.cpp (ON when top-level)
#   PDEM_BUILD_BENCH     bench/bench_*.cpp, Google Benchmark       (OFF)
#   PDEM_NATIVE          -march=native for examples and benchmarks (ON)
#   PDEM_SANITIZE        ASan + UBSan for the tests                (OFF)
#   PDEM_WERROR          -Werror for tests, examples, benchmarks   (OFF; ON in CI)
#   PDEM_MPI             the MPI layer pdem::mpi: AUTO, ON, OFF     (AUTO: when an MPI is found)
cmake_minimum_required(VERSION 3.21...3.25)

project(pdem
  VERSION 0.1.0
  DESCRIPTION "Header-only C++20 coupled peridynamics + DEM fracture simulation"
  LANGUAGES CXX)

list(PREPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)

option(PDEM_BUILD_TESTS "Build the doctest suites and the install_consumer test" ${PROJECT_IS_TOP_LEVEL})
option(PDEM_BUILD_EXAMPLES "Build the examples" ${PROJECT_IS_TOP_LEVEL})
option(PDEM_BUILD_BENCH "Build the Google Benchmark executables" OFF)
# Examples and benchmarks run where they are built; -march=native buys up
# to 1.9x on the double bond loop (vector square roots, and gathers where
# the core's are fast: the bond and contact kernels time gathers against
# scalar loads at run time and keep the faster, docs/performance.md "One
# build, every x86 core"). OFF for binaries that must run on other CPUs.
option(PDEM_NATIVE "Compile examples and benchmarks with -march=native" ON)
option(PDEM_SANITIZE "Compile the tests with AddressSanitizer and UBSan" OFF)
option(PDEM_WERROR "Turn warnings into errors in tests, examples and benchmarks" OFF)

# A header-only library has no build type of its own, but its tests, examples
# and benchmarks do: an unoptimised Eigen build is 10-100x slower, so an empty
# build type would make a plain `cmake -S . -B build` misleadingly slow.
get_property(pdem_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
if(PROJECT_IS_TOP_LEVEL AND NOT pdem_multi_config AND NOT CMAKE_BUILD_TYPE)
  message(STATUS "pdem: no CMAKE_BUILD_TYPE given, using Release")
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  set_property(CACHE CMAKE_BUILD_TYPE PROPERTY STRINGS Debug Release RelWithDebInfo MinSizeRel)
endif()

# Finds Eigen3, nanoflann, OpenMP (always), doctest (tests) and benchmark
# (bench); stops with the apt-get line when one is missing.
include(pdemDependencies)

# ---------------------------------------------------------------- library ---
add_library(pdem INTERFACE)
add_library(pdem::pdem ALIAS pdem)
target_compile_features(pdem INTERFACE cxx_std_20)
target_include_directories(pdem INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(pdem INTERFACE
  Eigen3::Eigen
  nanoflann::nanoflann
  OpenMP::OpenMP_CXX)

# ------------------------------------------- build-only helper targets ---
# Linked by tests, examples and benchmarks only; never installed or exported,
# so a consumer of pdem::pdem never inherits our warning or sanitizer flags.
add_library(pdem_warnings INTERFACE)
target_compile_options(pdem_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-Wall;-Wextra;-Wpedantic>
  $<$<AND:$<CXX_COMPILER_ID:GNU,Clang,AppleClang>,$<BOOL:${PDEM_WERROR}>>:-Werror>
  $<$<CXX_COMPILER_ID:MSVC>:/W4>
  $<$<AND:$<CXX_COMPILER_ID:MSVC>,$<BOOL:${PDEM_WERROR}>>:/WX>)
# GCC 12 at -O2/-O3 warns -Wrestrict inside libstdc++ for plain
# `"lit" + std::string` (GCC PR 105329, PR 105651): a false positive that
# -Werror would turn into a build failure on Debian 12's g++.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU"
   AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
   AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(pdem_warnings INTERFACE -Wno-restrict)
endif()

add_library(pdem_native INTERFACE)
if(PDEM_NATIVE)
  target_compile_options(pdem_native INTERFACE -march=native)
endif()

# The bond loop vectorises only when the compiler may drop errno from sqrt
# (-fno-math-errno; pdem never reads errno) and, for the bilinear law in
# double, may if-convert float<->double conversions (-fno-trapping-math).
# Neither changes a result: no reassociation, IEEE arithmetic throughout.
# Examples and benchmarks get both; docs/performance.md measures what they
# buy and tells applications to add them.
add_library(pdem_vector_math INTERFACE)
target_compile_options(pdem_vector_math INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-fno-math-errno;-fno-trapping-math>)

add_library(pdem_sanitize INTERFACE)
if(PDEM_SANITIZE)
  # -fno-sanitize-recover: UBSan otherwise prints and carries on, so a test
  # with undefined behaviour would still pass.
  # -fno-sanitize=alignment: GCC 12's alignment check is two fifths of a
  # test's compile time under ASan+UBSan at -O1 (contact_engine_test: 87 s
  # with it, 57 s without). The one aligned access the kernels rely on,
  # the records' _mm256_load_pd / _mm_load_ps (detail/records.hpp), faults
  # in hardware when misaligned, with or without the check. Every other
  # UBSan check stays on.
  target_compile_options(pdem_sanitize INTERFACE
    -fsanitize=address,undefined -fno-sanitize=alignment -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(pdem_sanitize INTERFACE -fsanitize=address,undefined)
endif()

# -------------------------------------------------------------------- MPI ---
# Optional: pdem::mpi (include/pdem/mpi/) links an MPI (Debian: libopenmpi-dev);
# the serial library neither needs nor sees it. AUTO: when one is found.
set(PDEM_MPI "AUTO" CACHE STRING "The MPI layer pdem::mpi: AUTO (when an MPI is found), ON (required), OFF")
set_property(CACHE PDEM_MPI PROPERTY STRINGS AUTO ON OFF)
# pdem uses MPI's C API: without the deprecated C++ bindings, whose headers
# warn under -Wextra (Open MPI 4.1: -Wcast-function-type).
set(MPI_CXX_SKIP_MPICXX TRUE)
if(PDEM_MPI STREQUAL "ON")
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "pdem: PDEM_MPI=ON but no MPI for C++ was found; on Debian: apt-get install libopenmpi-dev openmpi-bin")
  endif()
elseif(PDEM_MPI STREQUAL "AUTO")
  find_package(MPI QUIET COMPONENTS CXX)
elseif(NOT PDEM_MPI STREQUAL "OFF")
  message(FATAL_ERROR "pdem: PDEM_MPI = ${PDEM_MPI}: must be AUTO, ON or OFF")
endif()
if(MPI_CXX_FOUND AND NOT PDEM_MPI STREQUAL "OFF")
  add_library(pdem_mpi INTERFACE)
  add_library(pdem::mpi ALIAS pdem_mpi)
  target_link_libraries(pdem_mpi INTERFACE pdem MPI::MPI_CXX)
  message(STATUS "pdem: MPI layer pdem::mpi on (MPI ${MPI_CXX_VERSION}, ${MPIEXEC_EXECUTABLE})")
else()
  message(STATUS "pdem: MPI layer pdem::mpi off (PDEM_MPI=${PDEM_MPI}; no MPI found, or turned off)")
endif()

# -------------------------------------------------------- install/export ---
include(pdemInstall)

# ---------------------------------------------------------- subprojects ---
if(PDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PDEM_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(PDEM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
