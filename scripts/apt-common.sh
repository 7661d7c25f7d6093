# Sourced by install-deps.sh and install-ros-deps.sh, with their arguments, before their one
# `apt-get install` line: with `--list` that line prints its packages instead of installing them
# (scripts/check-deps.sh reads them); otherwise it runs as root, or through sudo.
export DEBIAN_FRONTEND=noninteractive
SUDO=""
if [ "${1:-}" = "--list" ]; then
  apt-get() { shift; printf '%s\n' "$@" | grep -v '^-'; }  # the one install line, as a list
else
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -q
fi
