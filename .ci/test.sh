#!/usr/bin/env bash
# The test command of README.md's Quick start, and stage "tests" of .ci/run:
# configure (Release unless told otherwise), build everything, run ctest.
# Extra arguments go to the configure step, e.g.  bash .ci/test.sh -DPDEM_WERROR=ON
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

cmake -S . -B build-tests -DPDEM_BUILD_TESTS=ON "$@"
cmake --build build-tests -j2
ctest --test-dir build-tests --output-on-failure -j2 --no-tests=error
