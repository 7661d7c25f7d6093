#!/usr/bin/env bash
# The main job: install, build, then plan the bundled default motion (the
# paper's 2 m rest-to-rest run, stretched to the 5 degree lean limit) and
# draw it. Writes out/trajectory.csv and out/trajectory.svg.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
mkdir -p out
./build/flatnav trajectory --request config/requests/rest_to_rest.yaml \
  --out out/trajectory.csv --svg out/trajectory.svg
echo "wrote out/trajectory.csv and out/trajectory.svg (open the SVG in a browser)"
