#!/usr/bin/env python3
"""What a call through the Python module costs over the C++ call (issue #37).

Targets: a plan through flatnav.Planner at most 5% over the C++ plan; a single-segment solve at most
1 us a call. Medians over repetitions, on the quiet machine:

    PYTHONPATH=build/python /usr/bin/python3 bench/bench_python.py [--bench-primitives build/bench/bench_primitives]

The plan's C++ time is the planner's own (PlanReport.planning_time_ms, measured inside the call);
the segment's is BM_PlanarRestToRestFromKeyframes of bench_primitives, the same solve.
"""
import argparse
import json
import pathlib
import statistics
import subprocess
import time

import flatnav

ROOT = pathlib.Path(__file__).resolve().parents[1]
QUERIES = [((2.5, 2.0), (25.0, 7.3)), ((3.0, 10.0), (20.0, 3.0)), ((10.0, 2.0), (2.5, 12.0)), ((28.0, 13.0), (5.0, 6.0))]


def segment_call_us(repetitions=25, calls=4000):
    robot = flatnav.Robot()
    a = flatnav.Keyframe(0, flatnav.at_rest(0), flatnav.at_rest(0))
    b = flatnav.Keyframe(1, flatnav.at_rest(1), flatnav.at_rest(0.5))
    for _ in range(calls):
        flatnav.solve_segment(robot, a, b, 2.0)
    times = []
    for _ in range(repetitions):
        begin = time.perf_counter()
        for _ in range(calls):
            flatnav.solve_segment(robot, a, b, 2.0)
        times.append((time.perf_counter() - begin) / calls * 1e6)
    return statistics.median(times)


def cpp_segment_us(bench_primitives):
    done = subprocess.run([bench_primitives, "--benchmark_filter=BM_PlanarRestToRestFromKeyframes$",
                           "--benchmark_repetitions=10", "--benchmark_report_aggregates_only=true",
                           "--benchmark_format=json"], capture_output=True, text=True, check=True)
    runs = json.loads(done.stdout)["benchmarks"]
    median = next(r for r in runs if r.get("aggregate_name") == "median")
    return median["real_time"] / (1000.0 if median["time_unit"] == "ns" else 1.0)


def plan_overhead(repetitions=15):
    planner = flatnav.Planner(str(ROOT / "config" / "maps" / "depot.yaml"))
    ratios = []
    for _ in range(repetitions):
        for start, goal in QUERIES:
            begin = time.perf_counter()
            report = planner.plan(start, goal)
            wall_ms = (time.perf_counter() - begin) * 1e3
            assert report.status == "ok", report.reason
            ratios.append(wall_ms / report.planning_time_ms - 1.0)
    return statistics.median(ratios), max(ratios)


def main():
    parser = argparse.ArgumentParser(description="Python call overhead over the C++ calls")
    parser.add_argument("--bench-primitives", default=str(ROOT / "build" / "bench" / "bench_primitives"))
    args = parser.parse_args()
    python_us = segment_call_us()
    cpp_us = cpp_segment_us(args.bench_primitives)
    median, worst = plan_overhead()
    print("single-segment solve: %.3f us a call from Python, %.3f us in C++ (%.3f us of binding)"
          % (python_us, cpp_us, python_us - cpp_us))
    print("plan through flatnav.Planner: median %.2f%% over the C++ plan (worst %.2f%%), depot, %d queries"
          % (100 * median, 100 * worst, 15 * len(QUERIES)))


if __name__ == "__main__":
    main()
