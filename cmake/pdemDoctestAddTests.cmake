# Replacement for doctest's doctestAddTests.cmake (doctest 2.4.9), the
# post-build script behind doctest_discover_tests(). tests/CMakeLists.txt
# points doctest at it through _DOCTEST_DISCOVER_TESTS_SCRIPT; the inputs
# (-D TEST_TARGET, TEST_EXECUTABLE, ...) and the generated CTest file are the
# same as doctest's. What it fixes:
#
# - Test names with an unbalanced square bracket, e.g. "restitution in
#   (0, 1]": CMake does not split a list at ';' inside [...], so doctest's
#   script glued every following test into one broken add_test() and ctest
#   stopped with "add_test called with incorrect number of arguments".
#   Here '[', ']' and ';' are encoded before any list operation and decoded
#   only when written out.
# - An empty suite list wrote a trailing "LABELS" that cleared any LABELS
#   passed in PROPERTIES; labels are now the PROPERTIES ones (if any) plus
#   the test's doctest suites, written only when there are some.
#
# Written after doctestAddTests.cmake (BSD 3-Clause, CMake / doctest).

cmake_minimum_required(VERSION 3.21)

set(_lsqb "__pdem_lsqb__")
set(_rsqb "__pdem_rsqb__")
set(_semi "__pdem_semi__")

function(_pdem_encode out text)
  string(REPLACE "[" "${_lsqb}" text "${text}")
  string(REPLACE "]" "${_rsqb}" text "${text}")
  string(REPLACE ";" "${_semi}" text "${text}")
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

function(_pdem_decode out text)
  string(REPLACE "${_lsqb}" "[" text "${text}")
  string(REPLACE "${_rsqb}" "]" text "${text}")
  string(REPLACE "${_semi}" ";" text "${text}")
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

# One CMake argument for the generated file: bare if safe, else a bracket
# argument. Takes and writes decoded text.
function(_pdem_arg out text)
  if(text STREQUAL "" OR text MATCHES "[^-./:a-zA-Z0-9_=+]")
    set(${out} "[==[${text}]==]" PARENT_SCOPE)
  else()
    set(${out} "${text}" PARENT_SCOPE)
  endif()
endfunction()

# Runs the test executable with an optional --test-case filter (one
# argument, never a list: test names may hold brackets) and the listing
# option; sets ${out} to its meaningful output lines, encoded, as a list.
function(_pdem_doctest_lines out filter option)
  if(filter STREQUAL "")
    execute_process(
      COMMAND ${TEST_EXECUTOR} "${TEST_EXECUTABLE}" "${option}"
      OUTPUT_VARIABLE output
      ERROR_VARIABLE output_err
      RESULT_VARIABLE result
      WORKING_DIRECTORY "${TEST_WORKING_DIR}")
  else()
    execute_process(
      COMMAND ${TEST_EXECUTOR} "${TEST_EXECUTABLE}" "${filter}" "${option}"
      OUTPUT_VARIABLE output
      ERROR_VARIABLE output_err
      RESULT_VARIABLE result
      WORKING_DIRECTORY "${TEST_WORKING_DIR}")
  endif()
  if(NOT result EQUAL 0)
    message(FATAL_ERROR
      "Error running test executable '${TEST_EXECUTABLE}' ${filter} ${option}:\n"
      "  Result: ${result}\n  Output: ${output}${output_err}\n")
  endif()
  _pdem_encode(output "${output}")
  string(REPLACE "\r" "" output "${output}")
  string(REPLACE "\n" ";" output "${output}")
  set(lines "")
  foreach(line IN LISTS output)
    if(line STREQUAL ""
       OR line MATCHES "^=+$"
       OR line MATCHES "^${_lsqb}doctest${_rsqb} ")
      continue()
    endif()
    list(APPEND lines "${line}")
  endforeach()
  set(${out} "${lines}" PARENT_SCOPE)
endfunction()

# Appends one argument (decoded text) to the string variable ${var}.
function(_pdem_append var text)
  _pdem_arg(q "${text}")
  set(${var} "${${var}} ${q}" PARENT_SCOPE)
endfunction()

if(NOT EXISTS "${TEST_EXECUTABLE}")
  message(FATAL_ERROR "Specified test executable '${TEST_EXECUTABLE}' does not exist")
endif()

# PROPERTIES as given; a LABELS entry (one value) is merged with the suites.
set(properties ${TEST_PROPERTIES})
set(base_labels "")
list(FIND properties LABELS at)
if(at GREATER_EQUAL 0)
  math(EXPR value_at "${at} + 1")
  list(LENGTH properties n)
  if(value_at LESS n)
    list(GET properties ${value_at} base_label)
    _pdem_encode(base_labels "${base_label}")
    list(REMOVE_AT properties ${value_at})
  endif()
  list(REMOVE_AT properties ${at})
endif()

set(spec "")
if(NOT "${TEST_SPEC}" STREQUAL "")
  set(spec "--test-case=${TEST_SPEC}")
endif()
_pdem_doctest_lines(tests "${spec}" --list-test-cases)

set(script "")
set(names "")
foreach(encoded IN LISTS tests)
  _pdem_decode(test "${encoded}")
  # doctest's filters split at ',' unless it is escaped.
  string(REPLACE "," "\\," filter "${test}")
  set(name "${TEST_PREFIX}${test}${TEST_SUFFIX}")

  # Labels stay encoded while they are a list.
  set(labels ${base_labels})
  if(TEST_ADD_LABELS)
    _pdem_doctest_lines(suites "--test-case=${filter}" --list-test-suites)
    list(APPEND labels ${suites})
  endif()

  set(command "")
  _pdem_append(command "${name}")
  foreach(arg IN LISTS TEST_EXECUTOR)
    _pdem_append(command "${arg}")
  endforeach()
  _pdem_append(command "${TEST_EXECUTABLE}")
  _pdem_append(command "--test-case=${filter}")
  if(NOT "${TEST_JUNIT_OUTPUT_DIR}" STREQUAL "")
    string(REGEX REPLACE "[/\\:\"|<>]" "-" file_name "${test}")
    _pdem_append(command "--reporters=junit")
    _pdem_append(command "--out=${TEST_JUNIT_OUTPUT_DIR}/${TEST_PREFIX}${file_name}${TEST_SUFFIX}.xml")
  endif()
  foreach(arg IN LISTS TEST_EXTRA_ARGS)
    _pdem_append(command "${arg}")
  endforeach()
  string(APPEND script "add_test(${command})\n")

  set(props "")
  _pdem_append(props "${name}")
  string(APPEND props " PROPERTIES")
  _pdem_append(props WORKING_DIRECTORY)
  _pdem_append(props "${TEST_WORKING_DIR}")
  foreach(p IN LISTS properties)
    _pdem_append(props "${p}")
  endforeach()
  if(labels)
    string(APPEND props " LABELS")
    foreach(label IN LISTS labels)
      _pdem_decode(label "${label}")
      _pdem_append(props "${label}")
    endforeach()
  endif()
  string(APPEND script "set_tests_properties(${props})\n")

  _pdem_append(names "${name}")
endforeach()

# The list of discovered tests, for scripts in TEST_INCLUDE_FILES.
string(APPEND script "set(${TEST_LIST}${names})\n")

file(WRITE "${CTEST_FILE}" "${script}")
