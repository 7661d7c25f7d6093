#!/usr/bin/env bash
# Runs every Google Benchmark program of a build folder (BUILD_DIR/bench/bench_*) and writes each
# one's results as Google Benchmark JSON, OUT/NAME.json, its console output as OUT/NAME.log and a
# record of the run as OUT/NAME.run.json (command line, environment knobs, source commit, the build
# folder's CMAKE_BUILD_TYPE, start time, exit code, wall time). docs/benchmarks.md is generated from those files:
#   python3 scripts/benchmarks_md.py OUT --out docs/benchmarks.md
#
# Usage: bash scripts/benchmarks.sh [--build-dir DIR] [--out DIR] [--only NAME[,NAME...]]
#                                   [--filter REGEX] [--min-time S] [--commit TEXT] [-- ARG...]
#   --build-dir DIR  the build folder whose bench/bench_* programs run (default: build)
#   --out DIR        where the files go (default: out/benchmarks); created if absent. A program's
#                    earlier files there are replaced; other programs' files are kept, so that
#                    several invocations with different --only can fill one folder
#   --only NAMES     run only these programs (comma-separated, e.g. bench_primitives,bench_sim)
#   --filter REGEX   --benchmark_filter for every program; a program none of whose benchmarks
#                    match is skipped
#   --min-time S     --benchmark_min_time, in seconds (a plain number; a trailing "s" is accepted).
#                    Benchmarks registered with a fixed iteration count ignore it
#   --commit TEXT    the source the programs were built from, as recorded (default: the source
#                    tree's HEAD, with "+local-changes" when tracked files differ from it)
#   -- ARG...        passed to every program as they are (e.g. --benchmark_repetitions=3)
# The programs read their own environment knobs (FLATNAV_BENCH_PAIRS, FLATNAV_BENCH_BUDGET_PAIRS,
# FLATNAV_BENCH_REPEATS, FLATNAV_BENCH_SEED, FLATNAV_BENCH_TRIPS, FLATNAV_BENCH_COLD_SAMPLES,
# FLATNAV_BENCH_VERBOSE; see docs/benchmarks.md); they pass through and are recorded. For steady
# figures run on an otherwise idle machine, pinned: taskset -c 1 bash scripts/benchmarks.sh.
# Exit: 0 when every program ran and exited 0, 1 when any failed, 2 on bad usage.
set -euo pipefail

usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; }
die() { echo "benchmarks.sh: $*" >&2; exit 2; }
json_string() { python3 -c 'import json, sys; print(json.dumps(sys.argv[1]))' "$1"; }

source_dir="$(cd "$(dirname "$0")/.." && pwd)"
build_dir="build"
out_dir="out/benchmarks"
only=""
filter=""
min_time=""
commit=""
pass=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) [[ $# -ge 2 ]] || die "--build-dir needs a folder"; build_dir="$2"; shift 2 ;;
    --build-dir=*) build_dir="${1#*=}"; shift ;;
    --out) [[ $# -ge 2 ]] || die "--out needs a folder"; out_dir="$2"; shift 2 ;;
    --out=*) out_dir="${1#*=}"; shift ;;
    --only) [[ $# -ge 2 ]] || die "--only needs program names"; only="$2"; shift 2 ;;
    --only=*) only="${1#*=}"; shift ;;
    --filter) [[ $# -ge 2 ]] || die "--filter needs a regular expression"; filter="$2"; shift 2 ;;
    --filter=*) filter="${1#*=}"; shift ;;
    --min-time) [[ $# -ge 2 ]] || die "--min-time needs seconds"; min_time="$2"; shift 2 ;;
    --min-time=*) min_time="${1#*=}"; shift ;;
    --commit) [[ $# -ge 2 ]] || die "--commit needs a text"; commit="$2"; shift 2 ;;
    --commit=*) commit="${1#*=}"; shift ;;
    --) shift; pass=("$@"); break ;;
    -h|--help) usage; exit 0 ;;
    *) usage >&2; die "unknown option '$1'" ;;
  esac
done

if [[ -n "$min_time" ]]; then
  min_time="${min_time%s}"
  [[ "$min_time" =~ ^[0-9]*\.?[0-9]+$ ]] || die "--min-time '$min_time' is not a number of seconds"
fi
[[ -d "$build_dir/bench" ]] || die "no bench/ folder in build folder '$build_dir' (build first: bash scripts/build.sh)"

if [[ -n "$only" ]]; then
  IFS=',' read -r -a wanted <<< "$only"
  for name in "${wanted[@]}"; do
    [[ -f "$build_dir/bench/$name" && -x "$build_dir/bench/$name" ]] || die "--only: no program '$name' in '$build_dir/bench'"
  done
fi
programs=()
for program in "$build_dir"/bench/bench_*; do
  [[ -f "$program" && -x "$program" ]] || continue
  name="$(basename "$program")"
  if [[ -n "$only" && ",$only," != *",$name,"* ]]; then continue; fi
  programs+=("$program")
done
[[ ${#programs[@]} -gt 0 ]] || die "no benchmark program in '$build_dir/bench'"

if [[ -z "$commit" ]]; then
  commit="$(git -C "$source_dir" rev-parse --short=12 HEAD 2>/dev/null || echo unknown)"
  if [[ "$commit" != unknown && -n "$(git -C "$source_dir" status --porcelain --untracked-files=no 2>/dev/null)" ]]; then
    commit="$commit+local-changes"
  fi
fi
common=()
if [[ -n "$filter" ]]; then common+=("--benchmark_filter=$filter"); fi
if [[ -n "$min_time" ]]; then common+=("--benchmark_min_time=$min_time"); fi
command_line="bash scripts/benchmarks.sh --build-dir $build_dir --out $out_dir"
if [[ -n "$only" ]]; then command_line+=" --only $only"; fi
if [[ -n "$filter" ]]; then command_line+=" --filter '$filter'"; fi
if [[ -n "$min_time" ]]; then command_line+=" --min-time $min_time"; fi
if [[ ${#pass[@]} -gt 0 ]]; then command_line+=" -- ${pass[*]}"; fi
env_knobs="$(env | grep -E '^FLATNAV_BENCH_[A-Z_]+=' | sort | tr '\n' ' ' | sed 's/ $//' || true)"
build_type="$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$build_dir/CMakeCache.txt" 2>/dev/null | head -n 1 || true)"

mkdir -p "$out_dir"
failed=0
ran=0
total_start=$SECONDS
for program in "${programs[@]}"; do
  name="$(basename "$program")"
  rm -f "$out_dir/$name.json" "$out_dir/$name.log" "$out_dir/$name.run.json"
  if [[ -n "$filter" && -z "$("$program" --benchmark_list_tests=true "--benchmark_filter=$filter" 2>/dev/null || true)" ]]; then
    echo "== $name: no benchmark matches --filter '$filter', skipped"
    continue
  fi
  echo "== $name"
  started="$(date -u +%Y-%m-%dT%H:%M:%SZ)"
  start=$SECONDS
  status=0
  "$program" "${common[@]}" "${pass[@]}" "--benchmark_out=$out_dir/$name.json" --benchmark_out_format=json 2>&1 |
    tee "$out_dir/$name.log" || status=${PIPESTATUS[0]}
  seconds=$((SECONDS - start))
  echo "== $name: exit $status, ${seconds} s"
  [[ $status -eq 0 ]] || failed=1
  ran=$((ran + 1))
  {
    echo "{"
    echo "  \"program\": $(json_string "$name"),"
    echo "  \"command\": $(json_string "$command_line"),"
    echo "  \"environment\": $(json_string "$env_knobs"),"
    echo "  \"source_commit\": $(json_string "$commit"),"
    echo "  \"build_type\": $(json_string "${build_type:-unknown}"),"
    echo "  \"started_utc\": $(json_string "$started"),"
    echo "  \"wall_time_s\": $seconds,"
    echo "  \"exit_code\": $status"
    echo "}"
  } > "$out_dir/$name.run.json"
done
echo "ran $ran program(s) into $out_dir in $((SECONDS - total_start)) s;" \
  "next: python3 scripts/benchmarks_md.py $out_dir --out docs/benchmarks.md"
exit $failed
