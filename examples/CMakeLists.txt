# Examples: every examples/<name>.cpp, every examples/paper/<name>.cpp (the
# source paper's scenes) and every examples/<name>/main.cpp (plus the other
# *.cpp beside it) becomes the executable <name>, built into
# build/examples/<name>:
#
#   examples/tour.cpp               ->  build/examples/tour
#   examples/paper/dc_test.cpp      ->  build/examples/dc_test
#   examples/brazilian/main.cpp     ->  build/examples/brazilian
#
# examples/ is on their include path: "support/cli.hpp" (option parsing,
# progress, checkpoint plumbing of the paper drivers), "paper/scenes.hpp".
#
# Linked with pdem::pdem and the warning flags; -march=native with PDEM_NATIVE
# (default ON) and -fno-math-errno -fno-trapping-math (pdem_vector_math).

# The paper drivers' option parsing (CLI11) and JSON (nlohmann-json): found
# here, for them only. Neither is a dependency of pdem::pdem or of the
# installed package; .ci/deps.sh installs both (libcli11-dev,
# nlohmann-json3-dev).
find_package(CLI11 2.1 CONFIG QUIET)
find_package(nlohmann_json 3.10 CONFIG QUIET)
if(NOT CLI11_FOUND OR NOT nlohmann_json_FOUND)
  message(FATAL_ERROR
    "pdem: the paper drivers (examples/paper/) need CLI11 >= 2.1 and nlohmann-json >= 3.10 "
    "(Debian: libcli11-dev nlohmann-json3-dev; bash .ci/deps.sh installs them), "
    "or configure with -DPDEM_BUILD_EXAMPLES=OFF")
endif()
add_library(pdem_example_support INTERFACE)
target_link_libraries(pdem_example_support INTERFACE CLI11::CLI11 nlohmann_json::nlohmann_json)

function(pdem_add_example name)
  if(TARGET ${name})
    message(FATAL_ERROR
      "pdem: example '${name}' (${ARGN}) clashes with an existing target of that name. Rename it.")
  endif()
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE pdem::pdem pdem_warnings pdem_native pdem_vector_math)
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
endfunction()

# The one-file examples need pdem only; the paper drivers also their support.
file(GLOB pdem_example_files CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
file(GLOB pdem_paper_files CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/paper/*.cpp")
list(SORT pdem_example_files)
list(SORT pdem_paper_files)
foreach(pdem_src IN LISTS pdem_example_files pdem_paper_files)
  get_filename_component(pdem_name "${pdem_src}" NAME_WLE)
  pdem_add_example(${pdem_name} "${pdem_src}")
  if(pdem_src IN_LIST pdem_paper_files)
    target_link_libraries(${pdem_name} PRIVATE pdem_example_support)
    # Under mpirun the paper drivers distribute their run (support/ranks.hpp).
    if(TARGET pdem_mpi)
      target_link_libraries(${pdem_name} PRIVATE pdem::mpi)
      target_compile_definitions(${pdem_name} PRIVATE PDEM_EXAMPLES_MPI=1)
    endif()
  endif()
endforeach()

file(GLOB pdem_example_mains CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*/main.cpp")
list(FILTER pdem_example_mains EXCLUDE REGEX "/(paper|support)/main\\.cpp$")
list(SORT pdem_example_mains)
foreach(pdem_main IN LISTS pdem_example_mains)
  get_filename_component(pdem_dir "${pdem_main}" DIRECTORY)
  get_filename_component(pdem_name "${pdem_dir}" NAME)
  file(GLOB pdem_sources CONFIGURE_DEPENDS "${pdem_dir}/*.cpp")
  list(SORT pdem_sources)
  pdem_add_example(${pdem_name} ${pdem_sources})
endforeach()

list(LENGTH pdem_example_files pdem_n_files)
list(LENGTH pdem_paper_files pdem_n_paper)
list(LENGTH pdem_example_mains pdem_n_dirs)
math(EXPR pdem_n "${pdem_n_files} + ${pdem_n_paper} + ${pdem_n_dirs}")
message(STATUS "pdem: ${pdem_n} example(s) from examples/")
