#!/usr/bin/env python3
"""Plans a trip across the depot, simulates the ballbot following it, and plots both.

    PYTHONPATH=build/python /usr/bin/python3 examples/plan_and_plot.py [--out plan_and_plot.png]

The picture: the map (obstacles black), the plan's path and the simulated ball's track on the left;
the planned and executed lean against time on the right, with the lean limit.
"""
import argparse
import math
import pathlib

import matplotlib

matplotlib.use("Agg")  # a file, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import flatnav  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
DEPOT = HERE.parent / "config" / "maps" / "depot.yaml"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--map", default=str(DEPOT), help="a map_server YAML, Moving AI .map or OctoMap .bt")
    parser.add_argument("--start", type=float, nargs=2, default=(2.5, 2.0), metavar=("X", "Y"))
    parser.add_argument("--goal", type=float, nargs=2, default=(25.0, 7.3), metavar=("X", "Y"))
    parser.add_argument("--out", default="plan_and_plot.png", help="the PNG to write")
    args = parser.parse_args()

    robot = flatnav.Robot()
    world = flatnav.load_map(args.map)
    report = flatnav.plan(world, tuple(args.start), tuple(args.goal), robot=robot)
    if report.status != "ok":
        raise SystemExit("no path: " + report.reason)
    planned = report.sample()
    sim = flatnav.simulate(robot, report.trajectory, controller="cascaded")
    executed = sim.log

    figure, (ax_map, ax_lean) = plt.subplots(1, 2, figsize=(13, 4.5), gridspec_kw={"width_ratios": [2, 1]})
    x0, y0 = world.origin_m
    extent = (x0, x0 + world.width * world.resolution_m, y0, y0 + world.height * world.resolution_m)
    ax_map.imshow(world.cells == 1, origin="lower", extent=extent, cmap="Greys", interpolation="nearest")
    ax_map.plot(planned["x"], planned["y"], label="plan", lw=2)
    ax_map.plot(executed["x"], executed["y"], "--", label="simulated ball", lw=1)
    ax_map.plot(*args.start, "go", label="start")
    ax_map.plot(*args.goal, "r*", ms=12, label="goal")
    ax_map.set(xlabel="x (m)", ylabel="y (m)", aspect="equal",
               title="%.1f s plan in %.1f ms" % (report.duration_s, report.planning_time_ms))
    ax_map.legend(loc="upper left", fontsize=8)
    degrees = 180.0 / math.pi
    ax_lean.plot(planned["t"], np.hypot(planned["lean_x"], planned["lean_y"]) * degrees, label="planned")
    ax_lean.plot(executed["t"], np.hypot(executed["lean_x"], executed["lean_y"]) * degrees, label="simulated")
    ax_lean.axhline(robot.limits.lean_limit_rad * degrees, color="k", ls=":", label="limit")
    ax_lean.set(xlabel="t (s)", ylabel="combined lean (deg)", title="lean")
    ax_lean.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(args.out, dpi=110)
    print("wrote %s: plan %s, %.1f s, simulated max lean %.2f deg" % (
        args.out, report.status, report.duration_s, sim.max_lean_rad * degrees))


if __name__ == "__main__":
    main()
