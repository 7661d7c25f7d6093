#!/usr/bin/env python3
"""Writes docs/benchmarks.md from the Google Benchmark JSON files of scripts/benchmarks.sh.

    python3 scripts/benchmarks_md.py RESULTS_DIR [--out FILE]

RESULTS_DIR holds NAME.json (--benchmark_out_format=json) and, optionally, NAME.run.json (the
record benchmarks.sh writes: command, environment knobs, source commit, wall time, exit code) for
each benchmark program NAME. Every figure on the page comes from those files; the prose that says
what each program measures, and the targets the issues set, are written here. Per program, one table
per set of counters: benchmark name, real and CPU time, iterations and every user counter, by its
name. With repetitions the `_median` aggregate is shown (else the median of the repetitions).
Counters named PREFIX_<number> for three or more numbers (a sweep, e.g. p99_over_1 ... p99_over_50)
get a table of their own, one column per number. Rows whose benchmark reported an error show it.

Exit: 0 when written, 2 on bad usage or when RESULTS_DIR holds no readable JSON. Python 3 standard
library only.
"""

import argparse
import json
import math
import os
import re
import statistics
import sys

# What each program measures: description, not figures (all figures come from the JSON).
PROGRAMS = {
    "bench_primitives": (
        "The flat-output core",
        "Single segments (one nonic per axis, the minimum-crackle QP), lean-limit stretching, keyframe "
        "chains through many keyframes (the linear-time block LDL' solve, one reused `ChainSolver`), "
        "automatic timing with the lean and speed limits inside the optimizer, motion-primitive library "
        "generation (both cores) and online regeneration of one primitive from a measured state, and the "
        "exact maximum combined lean of a segment. `per_segment` is the chain solve's time per segment; "
        "`evaluations` the timing optimizer's objective evaluations; `stretch_factor` how far the "
        "recovery was stretched to meet the lean limit; `primitives` and `segments` the library's size.",
    ),
    "bench_maps": (
        "Maps",
        "On the 2000 x 2000 Nav2 map `tests/data/maps/100by100_15.yaml`: reading it and building the "
        "exact clearance field (Euclidean distance transform), the clearance field alone, and the "
        "full-map grid Dijkstra. The continuous collision check of a 10 s chain beside a wall on a "
        "synthetic map; `steps` is the number of instants the check evaluated.",
    ),
    "bench_sim": (
        "Simulation",
        "A 10 s rest-to-rest plan executed by the cascaded controller at 500 Hz with RK4 physics at "
        "2 kHz (the log not kept); `x_real_time` is simulated time over wall time. The stopping "
        "trajectory from a pushed, leaning state, which the loop computes inside one 2 ms control step.",
    ),
    "bench_planner": (
        "Planner",
        "The Nav2-style harness: seeded random start and goal pairs more than 3 m apart on each map "
        "(`BM_Plan_<map>`), counted when the harness's own flood fill connects them for the footprint. "
        "Per-map setup (clearance field, planning map, `LatticePlanner`) is untimed, as a robot stack "
        "keeps it. Counters: `pairs` (connected pairs), `success_rate` (plans over pairs), `median_ms`, "
        "`p90_ms`, `max_ms` (planning time, as the planner reports it), `call_median_ms` and "
        "`call_p90_ms` (the whole call as a caller waits for it: the planning, the choice of map and the "
        "margin report), `smoothed` (share of plans that are the smooth chain), "
        "`grid_source` (plans whose keyframes came from the grid path), `stop_plans` and `stops` (plans "
        "that come to rest, under 0.05 m/s, away from start and goal, and how often), `duration_ratio` "
        "(median plan duration over the straight-line lower bound at the speed limit and the acceleration "
        "g tan(lean limit)), `path_bound_ratio` (the same bound along the shortest footprint path over the "
        "straight-line bound: what the map's geometry costs), `over_path_bound` (plan duration over the "
        "path bound: what the planner costs), `over_path_length` (plan length over that path's), "
        "`over_topp` and `over_topp_p90` (median and p90 of the plan duration over the time-optimal "
        "timing of its own path: |v| at most the speed limit, |a_x| and |a_y| at most g tan(lean limit)), "
        "`margin_kept` (share of plans that keep the default 5 cm margin: all planning here is with it, as "
        "`flatnav plan`'s is), `margin_missed` (plans that did not although the flood fill joins the pair "
        "for the footprint grown by the margin), `gap_under_1cm` and `gap_under_5cm` (plans whose "
        "footprint passes that close to an obstacle). "
        "`_Anytime300ms` is ARA* with a 300 ms budget, `_NoDivision` the lattice without keyframe "
        "division (`--keyframe-spacing 0`), `_OmplRrtConnect` OMPL's RRT-Connect as the keyframe source.\n\n"
        "`BM_Geometric/<map>_<planner>`: OMPL's RRT-Connect and BIT* alone on the same pairs, in the "
        "plane for the footprint: the time of `solve()` to a first path, unsimplified, 1 s at most "
        "(a geometric path, not a trajectory: the side-by-side figure).\n\n"
        "`BM_BudgetKept/<map>`: one `LatticePlanner` per map, the wall time around every call on "
        "connected pairs at budgets B of 1, 2, 5, 10, 20 and 50 ms. `p99_over_B` is the p99 wall time "
        "over the allowance B + max(10%, 0.5 ms) (target: at most 1), `max_ms_B` the largest wall time, "
        "`plans_B` the share of pairs that got a plan. `BM_BudgetKept_Ompl`: the largest planning time "
        "over the budget for RRT-Connect and BIT* on random pairs of `building2` at 100 and 500 ms "
        "(target: at most 1.1). The time columns of these campaign-style benchmarks are the whole "
        "campaign's, one iteration.",
    ),
    "bench_cold": (
        "Cold starts",
        "The first call in a fresh process, after only what its owner builds (the `Robot`; for plans "
        "also the map and the `LatticePlanner`), against the same call once the process is warm. Every "
        "sample is a child process of its own. `Segment`: a single segment with ten conditions per axis; "
        "`Stretch`: one segment stretched to the lean and speed limits (`flatnav trajectory`'s path); "
        "`Plan_<map>`: the first `LatticePlanner::plan` on a loaded map against the same query later, "
        "another goal planned in between. Counters: `first_us` and `warm_us` (medians over the samples), "
        "`first_over_warm` (their ratio), `first_us_max`, `samples`.\n\n"
        "`BM_PlanCommand/<map>[_Cached]`: `flatnav plan` as a whole process (map load, set-up, plan, "
        "CSV), the wall time from spawn to exit on 20 seeded pairs, from a copy of the map: without a "
        "cache, and after `flatnav map --cache`. Counters: `median_ms`, `p90_ms`, `max_ms`, `pairs`, "
        "`no_path`.",
    ),
    "bench_closed_loop": (
        "Closed loop and real time",
        "`BM_ResponseToAPush`: the response the navigator computes in the control step that notices a "
        "push (rejoin the plan with one regenerated segment, else a map-checked stopping trajectory), "
        "from 64 pushed states along the depot demo's plan (0.3 m/s in 64 directions, 5 cm of drift); "
        "`rejoined_fraction` is the share answered by a rejoin. `BM_MapCheckedStopAtAWall`: the slowest "
        "response, 0.5 m/s straight at a long wall 2 to 30 cm from touching it, where no one-segment stop "
        "clears and the braking stops are searched; `braking_fraction` is the share answered by one.\n\n"
        "`BM_PushedTrips/<map>`: seeded random trips, every one pushed (once, and again with probability "
        "1/2), through the simulation with the navigator as `flatnav run` drives it. `step_us_p50`, "
        "`_p99`, `_p999`, `_max`: the control step's wall time (the navigator's `respond`; waits for a "
        "search at a hand-over left out) over every step of every trip; `moving_search_ms_p50`, `_p90`, "
        "`_max` and `moving_searches`: searches from the moving stop, on the planning worker; `brakes` "
        "(stopping trajectories started), `stops` (trips that came to rest because no moving plan was "
        "found), `rejoins`, `stop_ms_max`, `rejoin_ms_max`, `trips`, `reached`.",
    ),
}

# The targets the issues set, by benchmark name (a regular expression on the run name).
TARGETS = [
    (r"^BM_OneAxisAllTenConditions$", "<= 0.2 us"),
    (r"^BM_OneAxisFinalPositionFree$", "<= 0.5 us"),
    (r"^BM_TwoAxisRecoveryWithLeanStretch$", "<= 20 us"),
    (r"^BM_ChainTwoAxes/1000$", "per_segment <= 0.3 us"),
    (r"^BM_AutoTiming20Keyframes$", "<= 5 ms"),
    (r"^BM_GenerateDefaultLibrary", "<= 1 s"),
    (r"^BM_RegeneratePrimitive$", "<= 2 us"),
    (r"^BM_LoadAndEdt2000$", "<= 100 ms"),
    (r"^BM_DijkstraFullMap2000$", "<= 150 ms"),
    (r"^BM_ContinuousCheck10s$", "<= 20 us"),
    (r"^BM_Cascaded10sPlan$", "x_real_time >= 5,000"),
    (r"^BM_StoppingTrajectoryAfterPush$", "< 2 ms (one control step)"),
    (r"^BM_ResponseToAPush$", "< 2 ms (one control step)"),
    (r"^BM_Cold/Segment$", "first_us <= 5"),
    (r"^BM_Cold/Plan_", "first_over_warm <= 1.5"),
    (r"^BM_PushedTrips/", "step p99.9 <= 100 us, max <= 1 ms; moving search p50 <= 2 ms, p90 <= 10 ms"),
    (r"^BM_BudgetKept/", "p99_over_B <= 1"),
    (r"^BM_BudgetKept_Ompl$", "worst_time_over_budget <= 1.1"),
    (r"^BM_Plan_(100by100_15|warehouse)$",
     "median_ms <= 2, p90_ms <= 6, max_ms <= 50; over_topp <= 1.08, over_topp_p90 <= 1.15; margin_missed = 0"),
    (r"^BM_Plan_building2?$", "median_ms <= 10; margin_missed = 0"),
    (r"^BM_PlanCommand/100by100_15", "median_ms <= 150"),
]

# Counters whose value is a time in seconds (Google Benchmark's inverted rates).
SECONDS_COUNTERS = {"per_segment"}
# Environment knobs of the programs (bench/bench_stats.hpp env_int), for the page's notes.
KNOBS = {
    "FLATNAV_BENCH_PAIRS": "bench_planner: pairs per map for BM_Plan_* and BM_Geometric (default 50)",
    "FLATNAV_BENCH_COMMAND_PAIRS": "bench_cold: pairs per map for BM_PlanCommand (default 20)",
    "FLATNAV_BENCH_BUDGET_PAIRS": "bench_planner: pairs per map for BM_BudgetKept (default 100)",
    "FLATNAV_BENCH_REPEATS": "bench_planner: passes over the pairs (each plans every pair once, so no query reuses a heuristic searched to its own goal); each pair's median time counts (default 1)",
    "FLATNAV_BENCH_SEED": "bench_planner, bench_closed_loop: the seed of the pairs and trips (default 42)",
    "FLATNAV_BENCH_TRIPS": "bench_closed_loop: pushed trips per map for BM_PushedTrips (default 40)",
    "FLATNAV_BENCH_COLD_SAMPLES": "bench_cold: child processes per benchmark (default 20)",
    "FLATNAV_BENCH_VERBOSE": "bench_planner: 1 lists every pair on stderr",
}
# The order of a program's counter columns (layout, not figures); counters not named here follow,
# in the JSON's (alphabetical) order.
COUNTER_ORDER = [
    "pairs", "success_rate", "median_ms", "p90_ms", "max_ms", "smoothed", "grid_source", "stop_plans", "stops",
    "duration_ratio", "path_bound_ratio", "over_path_bound", "over_path_length",
    "first_us", "warm_us", "first_over_warm", "first_us_max", "samples",
    "trips", "reached", "steps", "step_us_p50", "step_us_p99", "step_us_p999", "step_us_max",
    "moving_searches", "moving_search_ms_p50", "moving_search_ms_p90", "moving_search_ms_max",
    "brakes", "rejoins", "stop_ms_max", "rejoin_ms_max",
]
ORDER = ["bench_primitives", "bench_maps", "bench_sim", "bench_planner", "bench_cold", "bench_closed_loop"]
UNIT_SECONDS = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
MAX_COUNTER_COLUMNS = 9


def fail(message):
    print(f"benchmarks_md.py: {message}", file=sys.stderr)
    sys.exit(2)


def finite(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def significant(value, digits=3):
    """value with `digits` significant digits, no exponent for ordinary magnitudes."""
    if value == 0:
        return "0"
    magnitude = math.floor(math.log10(abs(value)))
    decimals = max(0, digits - 1 - magnitude)
    text = f"{value:,.{decimals}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return text


def format_time(seconds):
    if not finite(seconds):
        return "–"
    if seconds == 0:
        return "0"
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("ns", 1e-9)):
        if abs(seconds) >= scale or unit == "ns":
            return f"{significant(seconds / scale)} {unit}"
    return "–"


def format_number(value):
    if value is None:
        return "–"
    if not finite(value):
        return str(value)
    if float(value).is_integer() and abs(value) < 1e15:
        return f"{int(value):,}"
    if abs(value) < 1e-3 or abs(value) >= 1e9:
        return f"{value:.3g}"
    return significant(value, 3 if abs(value) >= 1 else 2)


def format_counter(name, value):
    if name in SECONDS_COUNTERS and finite(value):
        return format_time(value)
    return format_number(value)


def seconds_of(row, key):
    value = row.get(key)
    scale = UNIT_SECONDS.get(row.get("time_unit", "ns"))
    return value * scale if finite(value) and scale else None


def error_of(row):
    """The error text of a row that reported one (error_occurred, or a skip with a message)."""
    if row.get("error_occurred"):
        return str(row.get("error_message") or "error")
    skipped = row.get("skipped")
    if skipped and skipped not in (0, "0", False, "none"):
        return str(row.get("skip_message") or row.get("error_message") or "skipped")
    return None


NON_COUNTERS = {
    "name", "family_index", "per_family_instance_index", "run_name", "run_type", "repetitions",
    "repetition_index", "threads", "iterations", "real_time", "cpu_time", "time_unit", "aggregate_name",
    "aggregate_unit", "error_occurred", "error_message", "skipped", "skip_message", "label",
    "big_o", "rms", "complexity_n",
}


def counters_of(row):
    return {k: v for k, v in row.items()
            if k not in NON_COUNTERS and (v is None or (isinstance(v, (int, float)) and not isinstance(v, bool)))}


class Result:
    """One benchmark as shown: its median over repetitions when there are any."""

    def __init__(self, name):
        self.name = name
        self.real_s = None
        self.cpu_s = None
        self.iterations = None
        self.repetitions = 1
        self.counters = {}
        self.error = None
        self.label = None


def display_name(run_name):
    """The run name without the suffixes that only repeat registration settings (the iteration count
    is in its own column)."""
    return re.sub(r"/(iterations:\d+|real_time|manual_time|min_time:[0-9.]+s?)(?=/|$)", "", str(run_name))


def collect(benchmarks):
    """Results in the programs' order, one per run name."""
    runs = {}
    order = []
    for row in benchmarks:
        if not isinstance(row, dict) or "name" not in row:
            continue
        run_name = display_name(row.get("run_name") or row["name"])
        if run_name not in runs:
            runs[run_name] = {"iterations": [], "median": None, "errors": []}
            order.append(run_name)
        entry = runs[run_name]
        error = error_of(row)
        if error:
            entry["errors"].append(error)
            continue
        if row.get("run_type") == "aggregate":
            if row.get("aggregate_name") == "median":
                entry["median"] = row
        else:
            entry["iterations"].append(row)

    results = []
    for run_name in order:
        entry = runs[run_name]
        result = Result(run_name)
        iterations, median = entry["iterations"], entry["median"]
        if median is not None:
            result.real_s, result.cpu_s = seconds_of(median, "real_time"), seconds_of(median, "cpu_time")
            result.counters = counters_of(median)
            result.repetitions = int(median.get("repetitions") or len(iterations) or 1)
        elif iterations:
            result.real_s = median_of([seconds_of(r, "real_time") for r in iterations])
            result.cpu_s = median_of([seconds_of(r, "cpu_time") for r in iterations])
            names = []
            for r in iterations:
                names += [n for n in counters_of(r) if n not in names]
            result.counters = {n: median_of([r.get(n) for r in iterations]) for n in names}
            result.repetitions = len(iterations)
            result.label = iterations[0].get("label")
        elif entry["errors"]:
            result.error = entry["errors"][0]
        else:
            continue
        if iterations:
            counts = [r.get("iterations") for r in iterations if finite(r.get("iterations"))]
            result.iterations = int(statistics.median(counts)) if counts else None
        results.append(result)
    return results


def median_of(values):
    """The median of the finite values; a non-finite one (NaN, inf) when there is nothing else."""
    good = [v for v in values if finite(v)]
    if good:
        return statistics.median(good)
    return next((v for v in values if isinstance(v, float)), None)


def target_of(name):
    for pattern, target in TARGETS:
        if re.search(pattern, name):
            return target
    return ""


def escape(text):
    return str(text).replace("|", "\\|").replace("\n", " ")


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(escape(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def series_of(names):
    """Counter prefixes with three or more numeric suffixes: {prefix: [suffix, ...]} (sorted)."""
    found = {}
    for name in names:
        m = re.fullmatch(r"(.+)_(\d+)", name)
        if m:
            found.setdefault(m.group(1), []).append(m.group(2))
    return {p: sorted(s, key=int) for p, s in found.items() if len(s) >= 3}


def counter_names(results):
    names = []
    for r in results:
        names += [n for n in r.counters if n not in names]
    ranked = [n for n in COUNTER_ORDER if n in names]
    return list(dict.fromkeys(ranked + names))


def render_group(results):
    """The tables for a group of results."""
    names = counter_names(results)
    series = series_of(names)
    in_series = {f"{p}_{s}" for p, suffixes in series.items() for s in suffixes}
    plain = [n for n in names if n not in in_series]
    with_targets = any(target_of(r.name) for r in results)
    any_reps = any(r.repetitions > 1 for r in results)

    def base_row(r):
        if r.error:
            return [f"`{r.name}`", f"error: {r.error}", "", ""]
        iterations = format_number(r.iterations) if r.iterations is not None else "–"
        if any_reps:
            iterations += f" x {r.repetitions}"
        return [f"`{r.name}`", format_time(r.real_s), format_time(r.cpu_s), iterations]

    out = []
    header = ["benchmark", "real time", "CPU time", "iterations x repetitions" if any_reps else "iterations"]
    chunks = [plain[i:i + MAX_COUNTER_COLUMNS] for i in range(0, len(plain), MAX_COUNTER_COLUMNS)] or [[]]
    for index, chunk in enumerate(chunks):
        first = index == 0
        head = (header if first else ["benchmark"]) + [f"`{n}`" for n in chunk]
        if first and with_targets:
            head.append("target")
        rows = []
        for r in results:
            row = base_row(r) if first else [f"`{r.name}`"]
            row += ["" if r.error or n not in r.counters else format_counter(n, r.counters[n]) for n in chunk]
            if first and with_targets:
                row.append(target_of(r.name))
            rows.append(row)
        out.append(table(head, rows))
    for prefix, suffixes in series.items():
        head = ["benchmark"] + [f"`{prefix}_{s}`" for s in suffixes]
        rows = [[f"`{r.name}`"] + ["" if r.error else format_counter(f"{prefix}_{s}", r.counters.get(f"{prefix}_{s}"))
                                   for s in suffixes] for r in results]
        out.append(table(head, rows))
    return out


def render_program(name, results):
    """Groups consecutive results into one table while their counters fit in one (no sweeps, at most
    MAX_COUNTER_COLUMNS columns together), and renders each group. A result with an error joins the
    group before it."""
    groups = []
    for r in results:
        if groups and not r.error and set(r.counters) == set(groups[-1][-1].counters):
            groups[-1].append(r)
            continue
        if groups:
            members = groups[-1] + [r]
            names = counter_names(members)
            if r.error or (not series_of(names) and len(names) <= MAX_COUNTER_COLUMNS):
                groups[-1] = members
                continue
        groups.append([r])
    parts = []
    for members in groups:
        parts += render_group(members)
    return parts


def derived_lines(name, results):
    """Figures computed from the results that the targets name."""
    by_name = {r.name: r for r in results}
    lines = []
    if name == "bench_primitives":
        a, b = by_name.get("BM_ChainTwoAxes/1000"), by_name.get("BM_ChainTwoAxes/10000")
        if a and b and finite(a.real_s) and finite(b.real_s) and a.real_s > 0:
            lines.append(f"Chain scaling, time(10,000 segments) / time(1,000): **{b.real_s / a.real_s:.2f}** "
                         "(target: at most 11).")
    return lines


def load_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        print(f"benchmarks_md.py: skipping {path}: {e}", file=sys.stderr)
        return None


def main():
    parser = argparse.ArgumentParser(description="Write docs/benchmarks.md from scripts/benchmarks.sh's JSON files.")
    parser.add_argument("results", help="folder of NAME.json (and NAME.run.json) files")
    default_out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docs", "benchmarks.md")
    parser.add_argument("--out", default=os.path.normpath(default_out), help="the Markdown file ('-': stdout)")
    args = parser.parse_args()
    if not os.path.isdir(args.results):
        fail(f"'{args.results}' is not a folder")

    programs = {}
    for entry in sorted(os.listdir(args.results)):
        if not entry.endswith(".json") or entry.endswith(".run.json"):
            continue
        data = load_json(os.path.join(args.results, entry))
        if not isinstance(data, dict) or not isinstance(data.get("benchmarks"), list):
            continue
        name = entry[:-len(".json")]
        run = load_json(os.path.join(args.results, name + ".run.json")) if os.path.exists(
            os.path.join(args.results, name + ".run.json")) else None
        programs[name] = (data.get("context") or {}, collect(data["benchmarks"]), run if isinstance(run, dict) else {})
    if not programs:
        fail(f"no Google Benchmark JSON in '{args.results}' (run scripts/benchmarks.sh first)")
    names = [n for n in ORDER if n in programs] + sorted(n for n in programs if n not in ORDER)

    contexts = [programs[n][0] for n in names]
    first = next((c for c in contexts if c.get("host_name")), contexts[0])
    dates = sorted({str(c.get("date", ""))[:10] for c in contexts if c.get("date")})
    commits = sorted({str(programs[n][2].get("source_commit")) for n in names if programs[n][2].get("source_commit")})
    build_types = sorted({str(programs[n][2].get("build_type")) for n in names if programs[n][2].get("build_type")})
    total_s = sum(programs[n][2].get("wall_time_s", 0) or 0 for n in names)

    md = ["# Benchmarks", ""]
    md.append("<!-- Generated by scripts/benchmarks_md.py from the JSON of scripts/benchmarks.sh. Do not edit by hand. -->")
    md.append("")
    md.append("Every figure on this page was measured by the Google Benchmark programs in `bench/` and written "
              "here by `scripts/benchmarks_md.py`; none is typed by hand. To measure again on your machine:")
    md.append("")
    md.append("    bash scripts/benchmarks.sh --out out/benchmarks -- --benchmark_repetitions=3")
    md.append("    python3 scripts/benchmarks_md.py out/benchmarks --out docs/benchmarks.md")
    md.append("")
    md.append("Times, and counters, are the median over repetitions where there were repetitions. The targets "
              "are the ones the issues set. Anything else running on the machine (a build, a CI job) slows the "
              "figures down; the load average at each program's start is recorded below. Compare runs made "
              "on an idle machine, pinned (`taskset -c 1`).")
    md.append("")
    md.append("## Machine and run")
    md.append("")
    caches = first.get("caches") or []
    cache_text = ", ".join(
        f"L{c.get('level')} {c.get('type', '').lower()} {format_number((c.get('size') or 0) / 1024)} KiB"
        + (f" x {c.get('num_sharing')}" if c.get("num_sharing") else "") for c in caches) or "not reported"
    rows = [
        ["date", ", ".join(dates) or "not reported"],
        ["host name", str(first.get("host_name", "not reported"))],
        ["CPUs", f"{first.get('num_cpus', '?')} at {first.get('mhz_per_cpu', '?')} MHz"
                 + (", frequency scaling on" if first.get("cpu_scaling_enabled") else "")],
        ["caches", cache_text],
        ["flatnav source", ", ".join(commits) or "not recorded"],
        ["flatnav build type", ", ".join(build_types) or "not recorded"],
        ["Google Benchmark library's own build", str(first.get("library_build_type", "not reported"))],
    ]
    if total_s:
        rows.append(["wall time of the run", f"{total_s} s"])
    md.append(table(["", ""], rows))
    md.append("")
    run_rows = []
    for n in names:
        context, _, run = programs[n]
        load = context.get("load_avg")
        load_text = " / ".join(f"{x:.2f}" for x in load if finite(x)) if isinstance(load, list) else "–"
        command = run.get("command", "")
        env = run.get("environment", "")
        invocation = (f"`{env}` " if env else "") + (f"`{command}`" if command else "")
        status = run.get("exit_code")
        run_rows.append([n, str(context.get("date", "–")), load_text,
                         f"{run['wall_time_s']} s" if "wall_time_s" in run else "–",
                         "–" if status is None else str(status), invocation or "–"])
    md.append(table(["program", "started", "load average (1 / 5 / 15 min)", "wall time", "exit", "run by"], run_rows))
    md.append("")

    for n in names:
        context, results, _ = programs[n]
        title, prose = PROGRAMS.get(n, (n, ""))
        md.append(f"## {title} (`{n}`)")
        md.append("")
        if prose:
            md.append(prose)
            md.append("")
        if not results:
            md.append("No benchmark results in this file.")
            md.append("")
            continue
        for part in render_program(n, results):
            md.append(part)
            md.append("")
        for line in derived_lines(n, results):
            md.append(line)
            md.append("")

    md.append("## Settings")
    md.append("")
    md.append("The campaign-style programs read these environment variables (`bench/bench_stats.hpp`); "
              "`scripts/benchmarks.sh` passes them through and records the ones set (column \"run by\" above).")
    md.append("")
    md.append(table(["variable", "meaning"], [[f"`{k}`", v] for k, v in KNOBS.items()]))
    md.append("")
    md.append("Not run by `scripts/benchmarks.sh` (they are not Google Benchmark programs): "
              "`bash scripts/closed-loop-campaign.sh`, which runs `flatnav campaign` (1,000 seeded trips per "
              "controller over four maps: falls, contacts, stops, time lost to pushes, control-step times; "
              "writes `out/campaign/`; see [cli.md](cli.md#flatnav-campaign)), and "
              "`build/bench/tracking_on_plans [TRIPS_PER_MAP] [TORQUE_FEEDFORWARD]` (executed lean and "
              "tracking error against the plan, without pushes).")
    md.append("")

    text = "\n".join(md)
    if args.out == "-":
        sys.stdout.write(text)
    else:
        tmp = args.out + ".tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, args.out)
        print(f"wrote {args.out} ({len(names)} programs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
