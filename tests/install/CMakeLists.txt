# A downstream project, as a user would write it: proves that an installed
# pdem is usable through find_package alone. Built and run by the CTest test
# `install_consumer` (cmake/pdemInstallConsumerTest.cmake); by hand:
#
#   cmake --install build --prefix /tmp/pdem-prefix
#   cmake -S tests/install -B /tmp/consumer -DCMAKE_PREFIX_PATH=/tmp/pdem-prefix
#   cmake --build /tmp/consumer && /tmp/consumer/pdem_consumer
cmake_minimum_required(VERSION 3.21)
project(pdem_consumer LANGUAGES CXX)

# PDEM_EXPECTED_VERSION is set by the test so that the version file is
# exercised too; a real user would write find_package(pdem 0.1 CONFIG REQUIRED).
if(PDEM_EXPECTED_VERSION)
  find_package(pdem ${PDEM_EXPECTED_VERSION} EXACT CONFIG REQUIRED OPTIONAL_COMPONENTS mpi)
else()
  find_package(pdem CONFIG REQUIRED OPTIONAL_COMPONENTS mpi)
endif()
message(STATUS "pdem ${pdem_VERSION} from ${pdem_DIR}")

add_executable(pdem_consumer main.cpp)
target_link_libraries(pdem_consumer PRIVATE pdem::pdem)
target_compile_definitions(pdem_consumer PRIVATE
  "PDEM_CONSUMER_PACKAGE_VERSION=\"${pdem_VERSION}\"")

# The MPI component, when the installed pdem has it (PDEM_CONSUMER_MPI=ON:
# the test requires it, because the build under test has pdem::mpi).
if(PDEM_CONSUMER_MPI AND NOT pdem_mpi_FOUND)
  message(FATAL_ERROR "pdem_consumer: the installed pdem has no mpi component")
endif()
if(pdem_mpi_FOUND)
  add_executable(pdem_consumer_mpi mpi_main.cpp)
  target_link_libraries(pdem_consumer_mpi PRIVATE pdem::mpi)
endif()
