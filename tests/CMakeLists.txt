# Tests: one doctest executable per tests/**/*_test.cpp, discovered by CTest.
#
#   tests/bond/pmb_test.cpp   ->  executable bond_pmb_test
#   tests/solver_test.cpp     ->  executable solver_test
#
# Each doctest TEST_CASE becomes one CTest test named "<executable>:<case>"
# (so `ctest -R bond_pmb_test` runs one file). doctest test suites become
# CTest labels: put slow cases in the suite "long" to keep them out of the
# sanitizer run (`ctest -LE '^long$'`):
#
#   TEST_CASE("..." * doctest::test_suite("long")) { ... }
#   TEST_SUITE("long") { TEST_CASE(...) {...} }        // a whole block
#   TEST_SUITE_BEGIN("long"); ... TEST_SUITE_END();      // a whole file
#
# "long" means a case whose point is its length: thousands of steps of code
# that shorter cases run too (energy drift, stability sweeps, rupture at
# three loading rates). Its physics is checked in the Release run; under the
# sanitizers it would repeat the same code paths 5-10 times slower. A file
# that is long throughout (TEST_SUITE_BEGIN("long")) is not even built in a
# sanitizer build (PDEM_SANITIZE).
#
# Files are globbed with CONFIGURE_DEPENDS: a new *_test.cpp is picked up by
# the next build without re-running cmake by hand.

# doctest 2.4.9's discovery script breaks on test names with an unbalanced
# '[' or ']' (e.g. "in (0, 1]") and drops LABELS given in PROPERTIES; use
# ours (cmake/pdemDoctestAddTests.cmake, same inputs and output). The
# variable is doctest.cmake's own, read when doctest_discover_tests runs.
set(_DOCTEST_DISCOVER_TESTS_SCRIPT "${PROJECT_SOURCE_DIR}/cmake/pdemDoctestAddTests.cmake")

add_library(pdem_doctest_main STATIC doctest_main.cpp)
target_link_libraries(pdem_doctest_main
  PUBLIC doctest::doctest
  PRIVATE pdem_warnings pdem_sanitize)
target_compile_features(pdem_doctest_main PUBLIC cxx_std_20)

# One precompiled header of doctest and <pdem/pdem.hpp> for the tests that
# include the whole library: parsing them is a fifth of such a test's
# compile time (contact_engine_test: -O2 17.6 -> 14.3 s; ASan+UBSan -O1
# 57 -> 46 s). Tests that include single headers compile without it, so they
# still check that those headers stand on their own.
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/pdem_test_pch.cpp" "// anchor of the tests' precompiled header\n")
add_library(pdem_test_pch OBJECT "${CMAKE_CURRENT_BINARY_DIR}/pdem_test_pch.cpp")
target_link_libraries(pdem_test_pch PRIVATE
  pdem::pdem pdem_doctest_main doctest::doctest pdem_warnings pdem_sanitize)
target_precompile_headers(pdem_test_pch PRIVATE <doctest/doctest.h> <pdem/pdem.hpp>)

file(GLOB_RECURSE pdem_test_sources
  CONFIGURE_DEPENDS
  RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}"
  "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
# tests/install/ is a separate consumer project, never part of this build.
list(FILTER pdem_test_sources EXCLUDE REGEX "^install/")
# tests/mpi/ run under mpiexec (below), not as plain executables.
list(FILTER pdem_test_sources EXCLUDE REGEX "^mpi/")
list(SORT pdem_test_sources)

set(pdem_test_count 0)
foreach(pdem_src IN LISTS pdem_test_sources)
  file(READ "${pdem_src}" pdem_text)
  if(PDEM_SANITIZE AND pdem_text MATCHES "\nTEST_SUITE_BEGIN\\(\"long\"\\);")
    continue()
  endif()
  math(EXPR pdem_test_count "${pdem_test_count} + 1")
  string(REGEX REPLACE "\\.cpp$" "" pdem_name "${pdem_src}")
  string(REPLACE "/" "_" pdem_name "${pdem_name}")
  if(TARGET ${pdem_name})
    message(FATAL_ERROR
      "pdem: tests/${pdem_src} would become executable '${pdem_name}', "
      "but a target of that name already exists. Rename the file.")
  endif()

  add_executable(${pdem_name} "${pdem_src}")
  target_link_libraries(${pdem_name} PRIVATE
    pdem::pdem pdem_doctest_main doctest::doctest pdem_warnings pdem_sanitize)
  # tests/scenes/ check the paper drivers' scene builders (examples/paper/scenes.hpp).
  if(pdem_src MATCHES "^scenes/")
    target_include_directories(${pdem_name} PRIVATE "${PROJECT_SOURCE_DIR}/examples")
  endif()
  # The bond loop and the contact kernel's load variants are vector code:
  # compile their tests as the benchmarks are, so that the vector loops are
  # the ones they check.
  if(pdem_src STREQUAL "solver/kernel_loads_test.cpp" OR pdem_src STREQUAL "solver/bond_runs_test.cpp")
    target_link_libraries(${pdem_name} PRIVATE pdem_native pdem_vector_math)
  else()
    if(pdem_text MATCHES "#include <pdem/pdem.hpp>")
      target_precompile_headers(${pdem_name} REUSE_FROM pdem_test_pch)
    endif()
  endif()
  # Tests run in build/tests/ and may write scratch files there.
  # OMP_WAIT_POLICY=PASSIVE: under `ctest -j2` two OpenMP tests share two
  # cores, and libgomp's default spin-waiting then makes each barrier cost a
  # time slice (a 1.5 s test took 40 s). Passive waiting changes neither the
  # thread count nor the results.
  # FAIL_REGULAR_EXPRESSION: a --test-case filter that matches nothing makes
  # doctest exit 0 having run nothing; count that as a failure.
  doctest_discover_tests(${pdem_name}
    TEST_PREFIX "${pdem_name}:"
    ADD_LABELS 1
    PROPERTIES
      TIMEOUT 600
      ENVIRONMENT OMP_WAIT_POLICY=PASSIVE
      FAIL_REGULAR_EXPRESSION "test cases: +0 \\|")
endforeach()

message(STATUS "pdem: ${pdem_test_count} test executable(s) from tests/**/*_test.cpp")

# install_consumer: `cmake --install` this build into a scratch prefix, then
# configure, build and run tests/install/ against it with find_package(pdem)
# (and, when this build has pdem::mpi, with its component "mpi").
add_test(NAME install_consumer
  COMMAND "${CMAKE_COMMAND}"
    "-DPDEM_BINARY_DIR=${PROJECT_BINARY_DIR}"
    "-DPDEM_CONFIG=$<CONFIG>"
    "-DPDEM_VERSION=${PROJECT_VERSION}"
    "-DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install"
    "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer"
    "-DCONSUMER_GENERATOR=${CMAKE_GENERATOR}"
    "-DCONSUMER_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
    "-DCONSUMER_MPI=$<TARGET_EXISTS:pdem_mpi>"
    -P "${PROJECT_SOURCE_DIR}/cmake/pdemInstallConsumerTest.cmake")
set_tests_properties(install_consumer PROPERTIES
  TIMEOUT 600
  LABELS install)

# readme_tour: README.md's tour is examples/tour.cpp byte for byte (the file
# CI builds and runs), so the tour a reader copies compiles.
add_test(NAME readme_tour
  COMMAND "${CMAKE_COMMAND}" "-DREADME=${PROJECT_SOURCE_DIR}/README.md"
    "-DSOURCE=${PROJECT_SOURCE_DIR}/examples/tour.cpp" -P "${PROJECT_SOURCE_DIR}/cmake/pdemCheckReadmeTour.cmake")
set_tests_properties(readme_tour PROPERTIES LABELS docs)

# docs_extending_snippets: every "// [name]" region of
# tests/docs/extending_test.cpp is in docs/extending.md verbatim.
add_test(NAME docs_extending_snippets
  COMMAND "${CMAKE_COMMAND}" "-DDOC=${PROJECT_SOURCE_DIR}/docs/extending.md"
    "-DSOURCE=${PROJECT_SOURCE_DIR}/tests/docs/extending_test.cpp" -P "${PROJECT_SOURCE_DIR}/cmake/pdemCheckDocSnippets.cmake")
set_tests_properties(docs_extending_snippets PROPERTIES LABELS docs)

# MPI tests (ctest label "mpi"): each tests/mpi/*_test.cpp runs on 1, 2, 3
# and 4 ranks under mpiexec, as "mpi_<name>:np<K>". Open MPI is told, by its
# environment variables, to accept more ranks than cores and a root user
# (CI containers); one rank prints, every rank checks.
if(TARGET pdem_mpi)
  file(GLOB pdem_mpi_tests CONFIGURE_DEPENDS RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}"
    "${CMAKE_CURRENT_SOURCE_DIR}/mpi/*_test.cpp")
  list(SORT pdem_mpi_tests)
  foreach(pdem_src IN LISTS pdem_mpi_tests)
    string(REGEX REPLACE "\\.cpp$" "" pdem_name "${pdem_src}")
    string(REPLACE "/" "_" pdem_name "${pdem_name}")
    add_executable(${pdem_name} "${pdem_src}")
    target_link_libraries(${pdem_name} PRIVATE pdem::mpi doctest::doctest pdem_warnings pdem_sanitize)
    set(pdem_mpi_env "OMP_NUM_THREADS=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
    # LeakSanitizer reports Open MPI's own allocations (measured: 8 KB and
    # 4.8 KB per rank under mpirun -np 2); ASan's other checks stay on.
    if(PDEM_SANITIZE)
      list(APPEND pdem_mpi_env "ASAN_OPTIONS=detect_leaks=0")
    endif()
    # Under the sanitizers, 2 and 3 ranks: one neighbour and two, the halo
    # and exchange code paths there are; 1 and 4 ranks run in Release.
    if(PDEM_SANITIZE)
      set(pdem_nps 2 3)
    else()
      set(pdem_nps 1 2 3 4)
    endif()
    foreach(pdem_np IN LISTS pdem_nps)
      add_test(NAME ${pdem_name}:np${pdem_np}
        COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${pdem_np} ${MPIEXEC_PREFLAGS}
                $<TARGET_FILE:${pdem_name}> ${MPIEXEC_POSTFLAGS})
      set_tests_properties(${pdem_name}:np${pdem_np} PROPERTIES
        LABELS mpi
        TIMEOUT 300
        ENVIRONMENT "${pdem_mpi_env}")
    endforeach()
  endforeach()
  # Hybrid: the contact test on 2 ranks of 2 OpenMP threads each (waiting
  # threads sleep: 4 threads share CI's 2 cores).
  if(NOT PDEM_SANITIZE)
    add_test(NAME mpi_distributed_contact_mpi_test:np2x2
      COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 ${MPIEXEC_PREFLAGS}
              $<TARGET_FILE:mpi_distributed_contact_mpi_test> ${MPIEXEC_POSTFLAGS})
    set_tests_properties(mpi_distributed_contact_mpi_test:np2x2 PROPERTIES
      LABELS mpi TIMEOUT 300
      ENVIRONMENT "OMP_NUM_THREADS=2;OMP_WAIT_POLICY=passive;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  endif()
  # The paper drivers under mpiexec write the serial run's files
  # (mpi/drivers_vs_serial.sh): the serial references once (a fixture),
  # then 1-4 ranks; on 3, a checkpoint resumed on 2 ranks.
  if(PDEM_BUILD_EXAMPLES)
    set(pdem_drivers_work "${CMAKE_CURRENT_BINARY_DIR}/mpi_drivers")
    set(pdem_drivers_sh "${CMAKE_CURRENT_SOURCE_DIR}/mpi/drivers_vs_serial.sh")
    add_test(NAME mpi_drivers:serial
      COMMAND bash ${pdem_drivers_sh} serial ${pdem_drivers_work} $<TARGET_FILE:dc_test> $<TARGET_FILE:crushable_stack>)
    set_tests_properties(mpi_drivers:serial PROPERTIES
      LABELS mpi FIXTURES_SETUP pdem_drivers_serial TIMEOUT 600 ENVIRONMENT "OMP_NUM_THREADS=1")
    foreach(pdem_np 1 2 3 4)
      add_test(NAME mpi_drivers:np${pdem_np}
        COMMAND bash ${pdem_drivers_sh} ${pdem_np} ${pdem_drivers_work} $<TARGET_FILE:dc_test>
                $<TARGET_FILE:crushable_stack> ${MPIEXEC_EXECUTABLE} ${MPIEXEC_PREFLAGS})
      set_tests_properties(mpi_drivers:np${pdem_np} PROPERTIES
        LABELS mpi FIXTURES_REQUIRED pdem_drivers_serial TIMEOUT 300
        ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
    endforeach()
    # Hybrid: 2 ranks of 2 OpenMP threads each (how a cluster runs one rank
    # per socket), against the same 1-thread serial run. Threads that wait
    # sleep: 4 threads share the 2 cores of CI.
    add_test(NAME mpi_drivers:np2x2
      COMMAND bash ${pdem_drivers_sh} 2 ${pdem_drivers_work} $<TARGET_FILE:dc_test>
              $<TARGET_FILE:crushable_stack> ${MPIEXEC_EXECUTABLE} ${MPIEXEC_PREFLAGS})
    set_tests_properties(mpi_drivers:np2x2 PROPERTIES
      LABELS mpi FIXTURES_REQUIRED pdem_drivers_serial TIMEOUT 300
      ENVIRONMENT "PDEM_DRIVERS_THREADS=2;OMP_NUM_THREADS=2;OMP_WAIT_POLICY=passive;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  endif()
endif()
