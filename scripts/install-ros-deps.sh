#!/usr/bin/env bash
# Installs the Debian 12 packages of flatnav's optional ROS 1 nodes (ros/) and their test: roscpp and
# the message libraries for the build, rosmaster, rostopic, roslaunch and rospy's message modules for
# the test and the launch file (about 100 packages, 40 s here). Run as root (or with sudo available).
# `--list` prints the packages instead of installing them (scripts/check-deps.sh reads it).
set -euo pipefail
source "$(dirname "$0")/apt-common.sh" "$@"
$SUDO apt-get install -y -q --no-install-recommends \
  pkg-config libroscpp-dev libnav-msgs-dev libgeometry-msgs-dev libstd-msgs-dev libros-rosgraph-msgs-dev libtf2-ros-dev \
  libactionlib-dev libmove-base-msgs-dev libdiagnostic-msgs-dev libsensor-msgs-dev libtrajectory-msgs-dev \
  python3-rosmaster python3-rostopic python3-rosparam python3-roslaunch python3-rospy python3-actionlib \
  python3-nav-msgs python3-geometry-msgs python3-std-msgs python3-rosbag python3-move-base-msgs \
  python3-sensor-msgs python3-trajectory-msgs python3-diagnostic-msgs catkin
