#!/usr/bin/env bash
# The large closed-loop campaign: TRIPS seeded random trips per map (default 50;
# 4 maps = 200 trips) on the bundled depot map, tests/data/maps' warehouse and
# 100by100_15 and a generated room, some pushed. Prints success,
# falls, collisions and the median re-plan time per map and in total; exits 1
# unless every trip arrives. Needs a build (scripts/build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
./build/bench/campaign "$@"
