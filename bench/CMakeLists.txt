# Benchmarks (PDEM_BUILD_BENCH=ON): every bench/bench_<component>.cpp becomes
# the executable bench_<component> in build/bench/, linked with Google
# Benchmark. Each file provides its own main, i.e. ends with BENCHMARK_MAIN().
# Configure with -DCMAKE_BUILD_TYPE=Release (the default); PDEM_NATIVE (ON by
# default) and pdem_vector_math (top-level CMakeLists.txt) apply.

file(GLOB pdem_bench_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp")
list(SORT pdem_bench_sources)

foreach(pdem_src IN LISTS pdem_bench_sources)
  get_filename_component(pdem_name "${pdem_src}" NAME_WLE)
  if(TARGET ${pdem_name})
    message(FATAL_ERROR
      "pdem: bench/${pdem_name}.cpp clashes with an existing target '${pdem_name}'. Rename it.")
  endif()
  add_executable(${pdem_name} "${pdem_src}")
  target_link_libraries(${pdem_name} PRIVATE
    pdem::pdem benchmark::benchmark pdem_warnings pdem_native pdem_vector_math)
endforeach()

# pdem's side of bench/compare_lammps (a plain executable, not Google
# Benchmark): pdem_peer --case pd|dem ... (see bench/pdem_peer.cpp).
add_executable(pdem_peer pdem_peer.cpp)
target_link_libraries(pdem_peer PRIVATE pdem::pdem pdem_warnings pdem_native pdem_vector_math)

# The distributed PD step (docs/scaling.md), when pdem::mpi is built:
# mpirun -np R build/bench/pdem_mpi_step --per-D N --steps S.
if(TARGET pdem_mpi)
  add_executable(pdem_mpi_step mpi_step.cpp)
  target_link_libraries(pdem_mpi_step PRIVATE pdem::mpi pdem_warnings pdem_native pdem_vector_math)
endif()

list(LENGTH pdem_bench_sources pdem_n)
message(STATUS "pdem: ${pdem_n} benchmark(s) from bench/bench_*.cpp")
