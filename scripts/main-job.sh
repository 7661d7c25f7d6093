#!/usr/bin/env bash
# The main job: install, build, then on the bundled depot map (config/maps/)
# time a tour with flatnav (auto_time), execute it in the simulated ballbot with
# the cascaded controller and a push half-way, check the executed path against
# the map, and draw it. Writes out/plan.csv, out/plan.svg, out/simulation.csv
# and out/simulation.svg (the map with the planned and executed paths).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
mkdir -p out
./build/flatnav trajectory --request config/requests/depot_tour.yaml --out out/plan.csv --svg out/plan.svg
./build/flatnav simulate --trajectory out/plan.csv --out out/simulation.csv --map config/maps/depot.yaml \
  --push 8,0.6,-0.4 --svg out/simulation.svg | tee out/simulation.json
grep -q '"fell": false' out/simulation.json && grep -q '"collided": false' out/simulation.json
echo "wrote out/plan.svg and out/simulation.svg (open them in a browser)"
