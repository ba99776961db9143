#!/usr/bin/env bash
# Installs what pdem needs to build, test, benchmark and plot, on Debian or
# Ubuntu. Does nothing when everything is there.
#   bash .ci/deps.sh [extra-package ...]
#   as root:   apt-get update + apt-get install of the missing packages only
#   otherwise: prints the `sudo apt-get install ...` line and exits 1
set -euo pipefail

# make: cmake's default generator needs it, and --no-install-recommends
# would not pull it in with cmake.
# libcli11-dev, nlohmann-json3-dev: the paper drivers' options and JSON
# (examples/ only; not dependencies of the pdem package).
# libopenmpi-dev, openmpi-bin: the optional MPI layer pdem::mpi and its
# tests (ctest label mpi); the serial library builds without them.
# Extra package names given as arguments are added (.ci/run: clang and
# libomp-dev for its Clang stage).
packages=(cmake make g++ libeigen3-dev libnanoflann-dev doctest-dev libbenchmark-dev gnuplot-nox python3
          libcli11-dev nlohmann-json3-dev libopenmpi-dev openmpi-bin "$@")

if ! command -v dpkg-query >/dev/null 2>&1; then
  echo "deps: not a Debian-based system; install by hand: a C++20 compiler with OpenMP," \
       "CMake >= 3.21, Eigen >= 3.3, nanoflann, doctest, Google Benchmark, gnuplot, python3," \
       "and for the examples CLI11 >= 2.1 and nlohmann-json >= 3.10" >&2
  exit 0
fi

missing=()
for p in "${packages[@]}"; do
  if [[ "$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)" != "install ok installed" ]]; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "deps: all present (${packages[*]})"
  exit 0
fi

echo "deps: missing: ${missing[*]}"
if [[ "$(id -u)" -eq 0 ]]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
  echo "deps: installed ${missing[*]}"
else
  echo "deps: not root; install them with:" >&2
  echo "sudo apt-get install ${missing[*]}" >&2
  exit 1
fi
