# cmake -DREADME=README.md -DSOURCE=examples/tour.cpp -P cmake/pdemCheckReadmeTour.cmake
#
# Fails unless the code block of README.md's tour section (the first
# ```cpp block after the heading "## A tour") is byte for byte the file
# SOURCE, so the tour a reader copies is the one CI compiles and runs.
file(READ "${README}" text)
string(FIND "${text}" "\n## A tour" at)
if(at EQUAL -1)
  message(FATAL_ERROR "pdem: ${README} has no '## A tour' section")
endif()
string(SUBSTRING "${text}" ${at} -1 text)
string(FIND "${text}" "```cpp\n" open)
if(open EQUAL -1)
  message(FATAL_ERROR "pdem: the tour section of ${README} has no ```cpp block")
endif()
math(EXPR open "${open} + 7")
string(SUBSTRING "${text}" ${open} -1 text)
string(FIND "${text}" "```\n" close)
string(SUBSTRING "${text}" 0 ${close} block)
file(READ "${SOURCE}" code)
if(NOT block STREQUAL code)
  file(WRITE "${SOURCE}.from-readme" "${block}")
  message(FATAL_ERROR "pdem: the tour in ${README} differs from ${SOURCE}; the README's block is in "
                      "${SOURCE}.from-readme (diff the two, and change both)")
endif()
message(STATUS "pdem: the README tour is ${SOURCE}, byte for byte")
