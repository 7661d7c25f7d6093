#!/usr/bin/env bash
# The ROS 1 nodes: installs their packages, builds them in build-ros/ (the main build/ stays ROS-free,
# so install-deps.sh alone covers it), checks that the two install scripts cover that build, and runs
# the `ros` test label (private rosmasters on free ports: the lockstep end-to-end test, the real-robot
# test on the wall clock with the move_base action, and `flatnav run --bag` read back by rosbag; about
# 90 s), the `catkin` label (the package built, installed and launched in a catkin workspace; about
# 4 minutes), then the two end-to-end tests again on the nodes built with ThreadSanitizer
# (build-ros-tsan/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-ros-deps.sh
cmake -S . -B build-ros -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLATNAV_BUILD_ROS=ON -DFLATNAV_BUILD_PYTHON=OFF -DFLATNAV_BUILD_TESTS=OFF \
  -DFLATNAV_BUILD_BENCHMARKS=OFF -DFLATNAV_HEADER_CHECK=OFF
cmake --build build-ros -j "$(nproc)" --target flatnav_planner_node flatnav_sim_node flatnav_map_node flatnav
bash scripts/check-deps.sh --build-dir build-ros
ctest --test-dir build-ros --output-on-failure -L ros
# The package in a catkin workspace of its own (label `catkin`, about 4 minutes).
ctest --test-dir build-ros --output-on-failure -L catkin

# The same nodes built with ThreadSanitizer (build-ros-tsan/, -O1), and the end-to-end test run on
# them: any report fails the run. tests/ros/tsan.supp leaves out the reports inside the ROS
# libraries, which Debian does not build with ThreadSanitizer; flatnav's own threads (the planning
# worker, the planner node's publishing thread) stay checked.
cmake -S . -B build-ros-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DFLATNAV_BUILD_ROS=ON -DFLATNAV_BUILD_PYTHON=OFF -DFLATNAV_BUILD_TESTS=OFF -DFLATNAV_BUILD_BENCHMARKS=OFF -DFLATNAV_HEADER_CHECK=OFF \
  -DCMAKE_CXX_FLAGS="-fsanitize=thread" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread"
cmake --build build-ros-tsan -j "$(nproc)" --target flatnav_planner_node flatnav_sim_node flatnav_map_node
reports="$(mktemp -d)"
# The lockstep test's simulation at 2 times the wall clock, not 8: its searches from a moving state,
# several times slower under ThreadSanitizer, get four times the wall time before their hand-over.
TSAN_OPTIONS="log_path=$reports/tsan suppressions=$PWD/tests/ros/tsan.supp" FLATNAV_ROS_RATE_FACTOR=2 \
  /usr/bin/python3 tests/ros/test_ros_nodes.py build-ros-tsan/ros config/maps/depot.yaml
TSAN_OPTIONS="log_path=$reports/tsan suppressions=$PWD/tests/ros/tsan.supp" \
  /usr/bin/python3 tests/ros/test_ros_real_robot.py build-ros-tsan/ros config/maps/depot.yaml
if compgen -G "$reports/tsan.*" > /dev/null; then
  cat "$reports"/tsan.* >&2
  echo "ros-test: ThreadSanitizer reported on the ROS nodes (above)" >&2
  exit 1
fi
echo "ros-test: the ROS nodes under ThreadSanitizer: no reports"
