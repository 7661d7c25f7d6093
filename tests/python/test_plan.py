"""flatnav.plan on bundled maps, checked from Python against the map and the limits."""
import math

import numpy as np
import pytest

import flatnav


def check_plan_against_map(report, map_, robot, start, goal):
    assert report.status == "ok", report.reason
    s = report.sample(0.01)
    assert set(["t", "x", "y", "vx", "vy", "lean_x", "lean_y"]) <= set(s)
    # Boundary values: from rest at the start to rest at the goal.
    assert (s["x"][0], s["y"][0]) == pytest.approx(start, abs=1e-9)
    assert (s["x"][-1], s["y"][-1]) == pytest.approx(goal, abs=1e-6)
    for column in ("vx", "vy", "lean_x", "lean_y"):
        assert abs(s[column][0]) < 1e-9 and abs(s[column][-1]) < 1e-6, column
    # The footprint clear of the map at every sample, and the lean within the limit.
    assert np.all(map_.footprint_free(s["x"], s["y"], robot.footprint_radius_m))
    assert np.max(np.hypot(s["lean_x"], s["lean_y"])) <= robot.limits.lean_limit_rad * (1 + 1e-6)
    assert np.max(np.hypot(s["vx"], s["vy"])) <= robot.limits.speed_limit_mps * (1 + 1e-6)
    assert s["t"][-1] == pytest.approx(report.duration_s)


def test_a_plan_on_the_depot_keeps_its_footprint_off_the_map_and_its_lean_within_the_limit(depot_yaml):
    robot = flatnav.Robot()
    depot = flatnav.load_map(depot_yaml)
    report = flatnav.plan(depot_yaml, (2.5, 2.0), (25.0, 7.3))
    check_plan_against_map(report, depot, robot, (2.5, 2.0), (25.0, 7.3))
    assert report.planning_time_ms > 0 and report.expansions > 0
    assert report.min_clearance_m > 0


def test_plans_keep_the_margin_where_there_is_room_and_say_where_they_do_not(depot_yaml):
    robot = flatnav.Robot()
    depot = flatnav.load_map(depot_yaml)
    roomy = flatnav.plan(depot_yaml, (2.5, 2.0), (25.0, 7.3))
    assert roomy.margin_m == pytest.approx(0.05) and roomy.margin_kept
    s = roomy.sample(0.01)
    # Every sample's footprint grown by the margin (less the check's 2 mm tolerance) is free.
    assert np.all(depot.footprint_free(s["x"], s["y"], robot.footprint_radius_m + 0.048))
    assert roomy.min_clearance_m >= 0.048
    # Without a margin the report says it was not kept; the tightest point is where the gap is.
    bare = flatnav.Planner(depot, margin_m=0.0)
    assert bare.margin_m == 0.0
    report = bare.plan((2.5, 2.0), (25.0, 7.3))
    assert report.status == "ok" and not report.margin_kept
    x, y = report.tightest_point_m
    gap = depot.clearance_m([x], [y])[0] - robot.footprint_radius_m
    assert gap == pytest.approx(report.min_clearance_m, abs=1e-6)
    with pytest.raises(flatnav.InputError, match="margin_m"):
        flatnav.plan(depot_yaml, (2.5, 2.0), (25.0, 7.3), margin_m=-0.1)
    assert flatnav.plan(depot_yaml, (2.5, 2.0), (10.0, 2.0), planner="ompl-rrtconnect").margin_kept


def test_a_planner_answers_query_after_query_on_a_generated_hard_map(data_maps):
    robot = flatnav.Robot()
    map_ = flatnav.load_map(str(data_maps / "arena.map"))
    planner = flatnav.Planner(map_)
    free = np.argwhere(map_.clearance > 1.0)  # (iy, ix) of cells with room for the footprint
    rng = np.random.default_rng(7)
    pairs = 0
    for _ in range(6):
        a, b = free[rng.integers(len(free), size=2)]
        start = tuple(map_.origin_m + (a[::-1] + 0.5) * map_.resolution_m)
        goal = tuple(map_.origin_m + (b[::-1] + 0.5) * map_.resolution_m)
        if math.dist(start, goal) < 2.0:
            continue
        report = planner.plan(start, goal, time_budget_ms=5000)
        if report.status == "ok":
            check_plan_against_map(report, map_, robot, start, goal)
            pairs += 1
        else:
            assert report.reason  # a no_path says why
    assert pairs >= 1


def test_the_ompl_planner_is_there_too(depot_yaml):
    report = flatnav.plan(depot_yaml, (2.5, 2.0), (10.0, 2.0), planner="ompl-rrtconnect")
    assert report.status == "ok" and report.source == "ompl"


def test_a_goal_in_an_obstacle_is_no_path_with_its_reason(depot_yaml):
    depot = flatnav.load_map(depot_yaml)
    iy, ix = np.argwhere(depot.cells == 1)[len(np.argwhere(depot.cells == 1)) // 2]
    wall = tuple(depot.origin_m + (np.array([ix, iy]) + 0.5) * depot.resolution_m)
    report = flatnav.plan(depot, (2.5, 2.0), wall)
    assert report.status == "no_path"
    assert "goal" in report.reason
    assert report.trajectory is None
    with pytest.raises(flatnav.InputError, match="no trajectory"):
        report.sample()


def test_samples_are_views_of_one_buffer_not_copies(depot_yaml):
    s = flatnav.plan(depot_yaml, (2.5, 2.0), (6.0, 2.0)).sample()
    assert not s["x"].flags.writeable and not s["x"].flags.owndata
    assert s["x"].strides == s["y"].strides and s["x"].strides[0] > 8  # strided over the samples
    assert s["t"][1] - s["t"][0] == pytest.approx(flatnav.Robot().control_period_s)
