#!/usr/bin/env bash
# Installs every Debian package that flatnav's build, tests and main job use (Debian 12).
# Run as root (or with sudo available). Safe to run again: apt-get skips what is installed.
# `--list` prints the packages of the install line below instead of installing them:
# scripts/check-deps.sh reads it to verify, after a build, that they cover every system header
# and library the build touched.
#
# OMPL's CMake configuration links the unversioned Boost libraries (libboost_serialization.so,
# libboost_filesystem.so, libboost_system.so), which only the three Boost -dev packages ship.
# clang-format and clang-tidy are for scripts/format.sh and scripts/tidy.sh, clang and
# libclang-rt-14-dev (libFuzzer) for scripts/fuzz.sh: .ci/run runs all three. The Python module is
# for Debian's /usr/bin/python3: pybind11, NumPy, pytest for its tests, matplotlib for its example and
# Dask (python3-distributed) for campaigns in shards.
set -euo pipefail
source "$(dirname "$0")/apt-common.sh" "$@"
$SUDO apt-get install -y -q --no-install-recommends \
  cmake g++ ninja-build \
  libeigen3-dev libyaml-cpp-dev libcli11-dev libnlopt-dev liboctomap-dev libompl-dev libpng-dev \
  libboost-serialization-dev libboost-filesystem-dev libboost-system-dev \
  libgtest-dev libbenchmark-dev \
  clang-format clang-tidy clang libclang-rt-14-dev \
  python3-dev pybind11-dev python3-numpy python3-pytest python3-matplotlib python3-distributed
