#!/usr/bin/env bash
# The main job: install, build, then `flatnav run` with no arguments: on the
# bundled depot map (config/maps/, from Nav2) plan from one corner to the far
# aisle, execute the plan in the simulated ballbot with the cascaded controller,
# push it on the way, re-plan, stop at the goal, and check the executed path
# against the map. Writes out/run/plan.csv, out/run/simulation.csv and
# out/run/run.svg (the trip over the map, lean and speed over time); fails when
# the robot falls, touches anything or does not arrive. Also draws the planner's
# view of the same query in out/plan.svg.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
mkdir -p out
./build/flatnav run | tee out/run.json
./build/flatnav plan --map config/maps/depot.yaml --start 2.5,2 --goal 25,7.3 --out out/plan.csv --svg out/plan.svg
echo "wrote out/run/run.svg and out/plan.svg (open them in a browser)"
