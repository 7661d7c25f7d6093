#!/usr/bin/env bash
# The closed-loop campaign (`flatnav campaign`): 1,000 seeded random trips per
# controller (cascaded, LQR, inverse dynamics by default) over the bundled depot
# map, tests/data/maps' warehouse and 100by100_15, and a generated room with
# doors, about half of them pushed (0.2-0.5 m/s, random direction), on every
# core with a progress bar. Prints one line per map and controller, the trips
# that failed or leaned past the emergency limit (as flatnav run arguments),
# and writes out/campaign/campaign.json (p50 / p99 / max per controller) and
# out/campaign/campaign.svg (histograms, one colour per controller). Exits 1
# unless every trip arrives without a fall or a contact. Needs a build
# (scripts/build.sh). Options pass through: --trips, --seed, --controllers,
# --map, --rooms, --jobs, --out-dir, --robot (see --help).
set -euo pipefail
cd "$(dirname "$0")/.."
./build/flatnav campaign "$@"
