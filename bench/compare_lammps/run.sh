#!/usr/bin/env bash
# pdem vs LAMMPS speed comparison. See README.md in this directory.
#   bench/compare_lammps/run.sh [--work DIR] [--pdem BIN] [--procs 1,2] ...
# All logic lives in compare.py (python3, standard library only).
set -euo pipefail
exec python3 "$(dirname "$0")/compare.py" "$@"
