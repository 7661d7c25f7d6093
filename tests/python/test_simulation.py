"""Closed-loop simulation and trips from Python."""
import math

import numpy as np
import pytest

import flatnav


def test_a_simulated_plan_ends_at_rest_at_its_goal(depot_yaml):
    robot = flatnav.Robot()
    report = flatnav.plan(depot_yaml, (2.5, 2.0), (8.0, 2.5))
    assert report.status == "ok"
    sim = flatnav.simulate(robot, report.trajectory, controller="cascaded", settle_s=3.0)
    log = sim.log
    assert not sim.fell
    assert math.hypot(log["x"][-1] - 8.0, log["y"][-1] - 2.5) < 0.02
    assert math.hypot(log["vx"][-1], log["vy"][-1]) < 0.01
    assert log["t"][-1] == pytest.approx(report.duration_s + 3.0, abs=2 * robot.control_period_s)
    assert sim.max_lean_rad < robot.limits.emergency_lean_rad


def test_a_trip_with_a_push_arrives_without_contact(depot_yaml):
    trip = flatnav.run_trip(depot_yaml, (2.5, 2.0), (12.0, 2.0), pushes=[(3.0, 0.4, 0.3)])
    assert trip.outcome == "reached"
    assert trip.min_clearance_m > 0 and not trip.fell
    assert trip.replans >= 1  # the push was answered
    assert np.all(np.isfinite(trip.log["x"]))
