#!/usr/bin/env bash
# The main job: install, build, then on the bundled depot map (config/maps/)
# plan from one corner to the far aisle with flatnav's lattice planner, execute
# the plan in the simulated ballbot with the cascaded controller and a push on
# the way, check the executed path against the map, and draw both. Writes
# out/plan.csv, out/plan.svg (map, lattice keyframes, plan), out/simulation.csv
# and out/simulation.svg (map, planned and executed paths).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
mkdir -p out
./build/flatnav plan --map config/maps/depot.yaml --start 2.5,2 --goal 25,7.3 --out out/plan.csv --svg out/plan.svg
./build/flatnav simulate --trajectory out/plan.csv --out out/simulation.csv --map config/maps/depot.yaml \
  --push 8,0.3,-0.2 --svg out/simulation.svg | tee out/simulation.json
grep -q '"fell": false' out/simulation.json && grep -q '"collided": false' out/simulation.json
echo "wrote out/plan.svg and out/simulation.svg (open them in a browser)"
