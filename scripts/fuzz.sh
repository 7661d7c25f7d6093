#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (AddressSanitizer + UBSan) and runs
# each for a bounded time. Usage: scripts/fuzz.sh [SECONDS_PER_TARGET] (default 60).
# Crashes are written to build-fuzz/<target>-crash-*; copy them into
# tests/fuzz/regressions/ and add a test.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ is needed (apt-get install clang libclang-rt-14-dev)"; exit 2; }
out=build-fuzz
mkdir -p "$out"
flags=(-std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -Iprimitives/include -Imaps/include -I/usr/include/eigen3)
common=(primitives/src/io/yaml_helpers.cpp maps/src/occupancy_grid.cpp maps/src/io/map_server.cpp)
for target in fuzz_pgm fuzz_map_yaml; do
  clang++ "${flags[@]}" "tests/fuzz/$target.cpp" "${common[@]}" -lyaml-cpp -o "$out/$target"
  mkdir -p "$out/corpus-$target"
  cp tests/fuzz/seeds/"$target"/* "$out/corpus-$target/" 2>/dev/null || true
  echo "== $target for ${seconds}s"
  "$out/$target" -max_total_time="$seconds" -max_len=4096 -artifact_prefix="$out/$target-" \
    "$out/corpus-$target" 2>&1 | grep -E "^#[0-9]+.*(DONE|pulse)|ERROR|SUMMARY|Done" | tail -3
done
