#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (AddressSanitizer + UBSan, in build-fuzz/)
# and runs each for a bounded time from its seed corpus (tests/fuzz/seeds/<target>/).
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...] (default 60 s, all eight).
# A finding is written to build-fuzz/<target>-crash-*: copy it to tests/fuzz/regressions/
# and add a test that reads it. Needs clang and libclang-rt-14-dev.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_pgm fuzz_map_yaml fuzz_moving_ai fuzz_octomap fuzz_trajectory_request
                                     fuzz_robot_yaml fuzz_library_yaml fuzz_trajectory_csv)
command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ is needed (apt-get install clang libclang-rt-14-dev)"; exit 2; }
out=build-fuzz
CC=clang CXX=clang++ cmake -S . -B "$out" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFLATNAV_FUZZ=ON \
  -DFLATNAV_BUILD_TESTS=OFF -DFLATNAV_BUILD_BENCHMARKS=OFF -DFLATNAV_BUILD_PYTHON=OFF >/dev/null
cmake --build "$out" --target "${targets[@]}"
failed=()
for target in "${targets[@]}"; do
  mkdir -p "$out/corpus-$target"
  cp tests/fuzz/seeds/"$target"/* "$out/corpus-$target/" 2>/dev/null || true
  echo "== $target for ${seconds}s"
  if ! "$out/tests/fuzz/$target" -max_total_time="$seconds" -max_len=8192 -rss_limit_mb=2048 \
      -artifact_prefix="$out/$target-" "$out/corpus-$target" >"$out/$target.log" 2>&1; then
    failed+=("$target")
  fi
  grep -E "^#[0-9]+.*DONE|ERROR|SUMMARY|runtime error|Done [0-9]" "$out/$target.log" | tail -3
done
if [ ${#failed[@]} -gt 0 ]; then echo "fuzz.sh: findings in ${failed[*]} (see $out/*-crash-*)"; exit 1; fi
echo "fuzz.sh: no findings"
