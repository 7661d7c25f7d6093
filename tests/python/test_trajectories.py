"""Segment and chain solves from Python, against the figures the C++ tests check."""
import math

import numpy as np
import pytest

import flatnav


def rest(t_s, x, y):
    return flatnav.Keyframe(t_s, flatnav.at_rest(x), flatnav.at_rest(y))


def nonic_smoothstep_max_second_derivative():
    s = np.linspace(0.0, 1.0, 100001)
    p2 = 2520 * s**3 - 12600 * s**4 + 22680 * s**5 - 17640 * s**6 + 5040 * s**7
    return np.max(np.abs(p2))


def test_a_rest_to_rest_stretch_is_the_closed_form_of_the_cpp_test():
    # tests/primitives/test_time_scaling.cpp, RestToRestStretchIsTheClosedForm: S = S0 + dS p(t/T), the
    # lean |dS| |p''| / (g T^2), so the shortest duration is sqrt(|dS| max|p''| / (g limit)). Half that
    # test's (2, 1) m, so that the lean binds before the 1 m/s speed limit does.
    robot = flatnav.Robot()
    limit = robot.limits.lean_limit_rad
    delta_s = robot.lambda1 * math.hypot(1.0, 0.5) / robot.ball_radius_m
    expected = math.sqrt(delta_s * nonic_smoothstep_max_second_derivative() / (robot.gravity_mps2 * limit))
    result = flatnav.solve_chain(robot, [rest(0, 0, 0), rest(2, 1, 0.5)], stretch=True)
    assert result.ok, result.status
    assert result.trajectory.duration_s == pytest.approx(expected, rel=1e-5)
    assert result.stretch_factor == pytest.approx(expected / 2.0, rel=1e-5)
    assert result.max_lean_rad == pytest.approx(limit, rel=1e-4)
    segment = flatnav.solve_segment(robot, rest(0, 0, 0), rest(2, 1, 0.5), 2.0, stretch=True)
    assert segment.trajectory.duration_s == pytest.approx(expected, rel=1e-5)


def test_a_chain_meets_its_keyframes_and_is_continuous_through_free_junctions():
    robot = flatnav.Robot()
    free = flatnav.Axis()  # nothing fixed
    via = flatnav.Keyframe(2.0, flatnav.Axis(x_m=1.0), flatnav.Axis(x_m=0.5, v_mps=0.2))
    keyframes = [rest(0, 0, 0), via, flatnav.Keyframe(4.0, free, free), rest(6, 3, 1)]
    result = flatnav.solve_chain(robot, keyframes)
    assert result.ok, result.status
    trajectory = result.trajectory
    assert trajectory.junction_times_s == pytest.approx([0, 2, 4, 6])
    at_via = trajectory.state(2.0)
    assert at_via["x"] == pytest.approx(1.0, abs=1e-9)
    assert (at_via["y"], at_via["vy"]) == pytest.approx((0.5, 0.2), abs=1e-9)
    end = trajectory.state(6.0)
    assert (end["x"], end["y"], end["vx"], end["lean_y"]) == pytest.approx((3, 1, 0, 0), abs=1e-9)
    # C4: lean, lean rate and lean acceleration continuous across each junction.
    for t in (2.0, 4.0):
        before, after = trajectory.state(t - 1e-7), trajectory.state(t + 1e-7)
        for key in ("x", "lean_x", "lean_rate_x", "lean_accel_x", "lean_y", "lean_accel_y"):
            assert before[key] == pytest.approx(after[key], abs=1e-5), (t, key)
    assert result.cost > 0


def test_automatic_timing_keeps_the_limits_and_underdetermined_chains_say_so():
    robot = flatnav.Robot()
    timed = flatnav.auto_time(robot, [rest(0, 0, 0), flatnav.Keyframe(0, flatnav.Axis(x_m=2), flatnav.Axis(x_m=1)),
                                      rest(0, 4, 0)])
    assert timed.ok, timed.status
    assert timed.max_lean_rad <= robot.limits.lean_limit_rad * (1 + 1e-6)
    assert timed.max_speed_mps <= robot.limits.speed_limit_mps * (1 + 1e-6)
    assert len(timed.durations_s) == 2 and timed.evaluations > 0
    free = flatnav.Axis()
    loose = flatnav.solve_chain(robot, [flatnav.Keyframe(0, free, free), flatnav.Keyframe(1, free, free)])
    assert not loose.ok and loose.status.startswith("underdetermined")
    assert loose.trajectory is None


def test_a_generated_library_saves_and_loads_back(tmp_path):
    robot = flatnav.Robot()
    library = flatnav.generate_library(robot)
    assert len(library) > 100
    table = library.table()
    assert np.all(table["duration_s"] > 0)
    path = tmp_path / "library.yaml"
    flatnav.save_library(str(path), library, robot)
    again = flatnav.load_library(str(path), robot)
    assert len(again) == len(library)
    assert np.array_equal(again.table()["dx"], table["dx"])
    primitive = library.trajectory(robot, 5)
    s = primitive.sample(0.01)
    assert (s["x"][-1], s["y"][-1]) == pytest.approx((table["dx"][5], table["dy"][5]), abs=1e-9)
