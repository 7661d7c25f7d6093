#!/usr/bin/env bash
# Configures and builds flatnav (Release) into build/; the CLI lands at build/flatnav.
# FLATNAV_WERROR=ON (as .ci/run sets it) makes every warning an error; unset, the build folder keeps
# what it was configured with.
set -euo pipefail
cd "$(dirname "$0")/.."
werror=()
if [ -n "${FLATNAV_WERROR:-}" ]; then werror=(-DFLATNAV_WERROR="$FLATNAV_WERROR"); fi
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLATNAV_BUILD_ROS=OFF "${werror[@]}"  # the ROS nodes: scripts/ros-test.sh
cmake --build build -j "$(nproc)"
