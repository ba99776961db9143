# Finds pdem's dependencies, or stops configuring with the one line that
# installs them. Included once from the top-level CMakeLists.txt.
#
#   always            Eigen3 (config), nanoflann (cmake/Findnanoflann.cmake),
#                     OpenMP (CXX)
#   PDEM_BUILD_TESTS  doctest (config; also brings doctest_discover_tests)
#   PDEM_BUILD_BENCH  benchmark (config)
#
# The apt-get line is indented so that CMake prints it verbatim instead of
# re-wrapping it (it must stay copy-pasteable). A macro, not a function:
# find_package must set its variables in the caller's scope.

set(PDEM_APT_LINE "sudo apt-get install libeigen3-dev libnanoflann-dev doctest-dev libbenchmark-dev")

macro(pdem_dependency_missing what debian_package)
  message(FATAL_ERROR
    "pdem: ${what} was not found (Debian/Ubuntu package: ${debian_package}).\n"
    "Install pdem's dependencies with:\n"
    "  ${PDEM_APT_LINE}\n"
    "or run `bash .ci/deps.sh` from the source tree (as root it installs them; "
    "otherwise it prints the line above for the missing ones).\n"
    "Elsewhere, point CMAKE_PREFIX_PATH at your installation.")
endmacro()

find_package(Eigen3 3.3 CONFIG QUIET)
if(NOT Eigen3_FOUND OR NOT TARGET Eigen3::Eigen)
  pdem_dependency_missing("Eigen3 (>= 3.3, CMake package config)" libeigen3-dev)
endif()

find_package(nanoflann QUIET)
if(NOT nanoflann_FOUND)
  pdem_dependency_missing("nanoflann (nanoflann.hpp)" libnanoflann-dev)
endif()

find_package(OpenMP QUIET COMPONENTS CXX)
if(NOT OpenMP_CXX_FOUND)
  pdem_dependency_missing(
    "OpenMP for C++ (${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}; g++ ships it as libgomp, clang needs libomp-dev)"
    "g++ (or libomp-dev for clang)")
endif()

message(STATUS "pdem: Eigen3 ${Eigen3_VERSION}, nanoflann ${nanoflann_VERSION}, OpenMP ${OpenMP_CXX_VERSION}")

if(PDEM_BUILD_TESTS)
  find_package(doctest CONFIG QUIET)
  if(NOT doctest_FOUND OR NOT TARGET doctest::doctest)
    pdem_dependency_missing("doctest (CMake package config, needed because PDEM_BUILD_TESTS=ON)" doctest-dev)
  endif()
  # doctestConfig.cmake adds its own directory to CMAKE_MODULE_PATH only when
  # it defines the target itself; add it in case a parent project did that.
  if(doctest_DIR)
    list(APPEND CMAKE_MODULE_PATH "${doctest_DIR}")
  endif()
  include(doctest OPTIONAL RESULT_VARIABLE pdem_doctest_module)
  if(NOT pdem_doctest_module OR NOT COMMAND doctest_discover_tests)
    pdem_dependency_missing("doctest's CMake module doctest.cmake (doctest_discover_tests)" doctest-dev)
  endif()
  message(STATUS "pdem: doctest ${doctest_VERSION}")
endif()

if(PDEM_BUILD_BENCH)
  find_package(benchmark CONFIG QUIET)
  if(NOT benchmark_FOUND OR NOT TARGET benchmark::benchmark)
    pdem_dependency_missing("Google Benchmark (CMake package config, needed because PDEM_BUILD_BENCH=ON)" libbenchmark-dev)
  endif()
  message(STATUS "pdem: Google Benchmark ${benchmark_VERSION}")
endif()
