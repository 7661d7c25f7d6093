#!/usr/bin/env bash
# Runs clang-tidy (.clang-tidy's checks, warnings as errors) on every source of the libraries and
# the CLI, against a build's compile_commands.json (default build/, which has no ROS part). Exits
# non-zero on any finding. The compiler's own warnings are the build's to judge (-Werror there), not
# clang-tidy's.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
log=$(mktemp)
trap 'rm -f "$log"' EXIT
command -v clang-tidy >/dev/null || { echo "tidy.sh: clang-tidy not found (apt-get install clang-tidy)" >&2; exit 2; }
[ -f "$build/compile_commands.json" ] || { echo "tidy.sh: no $build/compile_commands.json (run scripts/build.sh)" >&2; exit 2; }
mapfile -t files < <(git ls-files 'primitives/src/*.cpp' 'control/src/*.cpp' 'maps/src/*.cpp' 'sim/src/*.cpp' \
  'io/src/*.cpp' 'planner/src/*.cpp' 'nav/src/*.cpp' 'trips/src/*.cpp' 'campaigns/src/*.cpp' 'apps/*.cpp')
printf '%s\n' "${files[@]}" | xargs -P "$(nproc)" -n 4 clang-tidy -p "$build" --quiet --extra-arg=-Wno-error 2>&1 |
  { grep -v -E '^[0-9]+ warnings? (and [0-9]+ errors? )?generated|^Suppressed [0-9]+ warnings|^Use -header-filter' || true; } |
  tee "$log"
if grep -q -E 'error:|warning:' "$log"; then
  echo "tidy.sh: clang-tidy found the above" >&2
  exit 1
fi
echo "tidy: $(( ${#files[@]} )) files clean"
