#!/usr/bin/env bash
# Installs the Debian packages flatnav builds against (Debian 12). Run as root
# (or with sudo available). Safe to run again: apt-get skips what is installed.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends \
  cmake g++ ninja-build \
  libeigen3-dev libyaml-cpp-dev libcli11-dev libnlopt-dev liboctomap-dev libompl-dev libpng-dev \
  libgtest-dev libbenchmark-dev
