#!/usr/bin/env bash
# The ROS package in a catkin workspace (ctest label `catkin`; scripts/ros-test.sh runs it): this
# repository's tracked files copied into a temporary workspace's src/, `catkin_make install`, then
# the installed robot.launch started from the install space on a private master: the map and the
# planner nodes come up and the map is published. About 4 minutes on 2 cores (flatnav's libraries
# are built again, in the workspace).
# Usage: test_catkin_workspace.sh REPOSITORY
set -euo pipefail
repo="$(cd "$1" && pwd)"
work="$(mktemp -d /tmp/flatnav-catkin-XXXXXX)"
launch_pid=""
cleanup() {
  if [ -n "$launch_pid" ]; then kill -INT "$launch_pid" 2>/dev/null || true; wait "$launch_pid" 2>/dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT
mkdir -p "$work/src/flatnav"
(cd "$repo" && git ls-files -z | xargs -0 cp --parents -P -t "$work/src/flatnav")
cd "$work"
# Debian's catkin runs its Python scripts with the interpreter CMake finds: the system one has catkin_pkg.
catkin_make install -j "$(nproc)" -DPYTHON_EXECUTABLE=/usr/bin/python3 > "$work/catkin.log" 2>&1 ||
  { tail -40 "$work/catkin.log"; echo "test_catkin_workspace: catkin_make install failed"; exit 1; }
for f in lib/flatnav/flatnav_planner_node lib/flatnav/flatnav_sim_node lib/flatnav/flatnav_map_node \
         share/flatnav/package.xml share/flatnav/launch/robot.launch share/flatnav/launch/sim.launch \
         share/flatnav/maps/depot.yaml share/flatnav/rviz/flatnav.rviz; do
  [ -e "install/$f" ] || { echo "test_catkin_workspace: install/$f is missing"; exit 1; }
done

# The installed launch file, from the install space alone.
set +u
source install/setup.bash
set -u
port="$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_HOSTNAME=127.0.0.1 ROS_LOG_DIR="$work/log"
roslaunch -p "$port" flatnav robot.launch > "$work/launch.log" 2>&1 &
launch_pid=$!
# The planner's own topics (its status) and the map's: both nodes are up.
topics=""
for _ in $(seq 1 300); do
  topics="$(rostopic list 2>/dev/null || true)"
  if grep -qx /flatnav/status <<< "$topics" && grep -qx /map <<< "$topics"; then break; fi
  sleep 0.1
done
grep -qx /flatnav/status <<< "$topics" && grep -qx /map <<< "$topics" ||
  { cat "$work/launch.log"; echo "test_catkin_workspace: the installed robot.launch did not start the nodes"; exit 1; }
timeout 20 rostopic echo -n 1 /map/info/width > "$work/width.txt" ||
  { cat "$work/launch.log"; echo "test_catkin_workspace: no /map from the installed launch file"; exit 1; }
grep -q 604 "$work/width.txt" || { cat "$work/width.txt"; echo "test_catkin_workspace: /map is not the depot"; exit 1; }
echo "test_catkin_workspace: built, installed and launched from $work/install"
