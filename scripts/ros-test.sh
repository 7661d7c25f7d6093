#!/usr/bin/env bash
# The ROS 1 nodes: installs their packages, builds them in build-ros/ (the main build/ stays ROS-free,
# so install-deps.sh alone covers it), checks that the two install scripts cover that build, and runs
# the `ros` test label (a private rosmaster on a free port, and `flatnav run --bag` read back by rosbag;
# about 20 s).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-ros-deps.sh
cmake -S . -B build-ros -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLATNAV_BUILD_ROS=ON -DFLATNAV_BUILD_TESTS=OFF \
  -DFLATNAV_BUILD_BENCHMARKS=OFF -DFLATNAV_HEADER_CHECK=OFF
cmake --build build-ros -j "$(nproc)" --target flatnav_planner_node flatnav_sim_node flatnav_map_node flatnav
bash scripts/check-deps.sh --build-dir build-ros
ctest --test-dir build-ros --output-on-failure -L ros
