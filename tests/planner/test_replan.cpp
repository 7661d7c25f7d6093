#include <gtest/gtest.h>

#include "flatnav/maps/collision.hpp"
#include "flatnav/planner/replan.hpp"
#include "flatnav/primitives/planar_extrema.hpp"
#include "flatnav/primitives/segment_qp.hpp"
#include "planner_test_support.hpp"

namespace flatnav {
namespace {

using test::kCmu;
using test::kRobot;

TEST(Rejoin, APushedStateRejoinsThePlanWithinTheLimitsAndClearOfTheMap) {
  const OccupancyGrid grid = test::walled_room();
  const ClearanceField field(grid);
  const PlanningMap map(field, kRobot.footprint_radius_m);
  const PlanResult plan = plan_on_lattice(kCmu, PlanningMap(field, kRobot.footprint_radius_m), test::library(),
                                          planning_problem(at_rest({2, 2}), {10.0, 2.0}));
  ASSERT_EQ(plan.status, PlanStatus::kOk);
  const Limits limits = limits_of(kRobot);
  int rejoined = 0, tried = 0, emergencies = 0;
  for (double t = 1.0; t < plan.chain.duration_s() - 1.0; t += 0.77) {
    ++tried;
    const auto samples = sample_trajectory(kCmu, plan.chain, 0.001);
    const TrajectorySample& now = samples[static_cast<std::size_t>(t / 0.001)];
    AxisState x = now.x, y = now.y;
    x.v_mps += 0.2, y.v_mps -= 0.15;                  // pushed
    x.lean_accel_radps2 = y.lean_accel_radps2 = 0.0;  // not measured
    const RejoinOptions options;
    const Rejoin r = rejoin_plan(kCmu, map, plan.chain, now.t_s, {x, y}, limits, options);
    if (r.status != RecoveryStatus::kOk) continue;
    ++rejoined;
    const PlanarSegment& first = r.chain.segments.front();
    const AxisState s0 = from_flat(kCmu, first.x.jet(0.0));
    EXPECT_NEAR(s0.x_m, x.x_m, 1e-9);
    EXPECT_NEAR(s0.v_mps, x.v_mps, 1e-9);
    EXPECT_NEAR(s0.lean_rad, x.lean_rad, 1e-9);
    EXPECT_NEAR(r.chain.start_time_s, now.t_s, 1e-12);
    EXPECT_LE(max_combined_lean_rad(first, kCmu.gravity_mps2),
              (r.emergency ? limits.emergency_plan_lean_rad() : kRobot.lean_limit_rad) * (1 + 1e-6));
    emergencies += r.emergency;
    const double speed_limit = kRobot.speed_limit_mps * (r.emergency ? options.emergency_speed_factor : 1.0);
    EXPECT_LE(max_speed_mps(first, kCmu), std::max(speed_limit, std::hypot(x.v_mps, y.v_mps)) * (1 + 1e-3));
    // The rest is the old plan: same end, later by the reported delay.
    const auto end = sample_trajectory(kCmu, r.chain, 0.01).back();
    EXPECT_NEAR(end.x.x_m, 10.0, 1e-8);
    EXPECT_NEAR(end.y.x_m, 2.0, 1e-8);
    EXPECT_NEAR(r.chain.start_time_s + r.chain.duration_s(), plan.chain.duration_s() + r.delay_s, 1e-6);
    for (const auto& s : sample_trajectory(kCmu, Chain{{first}, 0.0}, 0.01)) {
      ASSERT_TRUE(test::footprint_clear(grid, s.x.x_m, s.y.x_m, kRobot.footprint_radius_m));
    }
    // C4 where the rejoin segment meets the plan.
    if (r.chain.segments.size() > 1) {
      const FlatJet a = first.x.jet(first.duration_s()), b = r.chain.segments[1].x.jet(0.0);
      for (int d = 0; d <= 4; ++d) EXPECT_NEAR(a[d], b[d], 1e-6 * (1 + std::abs(b[d]))) << d;
    }
  }
  EXPECT_GE(rejoined, tried / 2) << rejoined << " of " << tried;
  EXPECT_LT(emergencies, rejoined);
}

TEST(Rejoin, PushedEarlyInALongSegmentItRejoinsInsideIt) {
  // One slow 12 s segment: its only keyframe is its end, far beyond the rejoin's lead.
  const OccupancyGrid grid = test::free_grid(240, 160, 0.05);
  const ClearanceField field(grid);
  const PlanningMap map(field, kRobot.footprint_radius_m);
  const PlanarSolution slow = solve_planar(
      kCmu, planar_problem(keyframe_at_state(0.0, at_rest({2, 4})), keyframe_at_state(0.0, at_rest({10, 4}))), 12.0);
  ASSERT_EQ(slow.status, SolveStatus::kOk);
  const Chain plan{{slow.segment}, 0.0};
  const double t_push_s = 1.0;
  PlanarState pushed = plan.state(kCmu, t_push_s);
  pushed.y.v_mps += 0.2;
  const RejoinOptions options;
  const Rejoin r = rejoin_plan(kCmu, map, plan, t_push_s, pushed, limits_of(kRobot), options);
  ASSERT_EQ(r.status, RecoveryStatus::kOk);
  ASSERT_EQ(r.chain.segments.size(), 2u);
  const double joined_s = t_push_s + r.chain.segments.front().duration_s();
  EXPECT_LE(joined_s - t_push_s, options.max_lead_s);
  // From the joint on, the chain is the plan's own curve, later by the delay.
  for (double t = joined_s; t <= r.chain.end_time_s(); t += 0.37) {
    const PlanarState a = r.chain.state(kCmu, t), b = plan.state(kCmu, t - r.delay_s);
    EXPECT_NEAR(a.x.x_m, b.x.x_m, 1e-9) << t;
    EXPECT_NEAR(a.y.x_m, b.y.x_m, 1e-9) << t;
    EXPECT_NEAR(a.x.v_mps, b.x.v_mps, 1e-9) << t;
  }
  EXPECT_NEAR(r.chain.end_time_s(), plan.end_time_s() + r.delay_s, 1e-9);
  const PlanarSegment &connector = r.chain.segments[0], &rest = r.chain.segments[1];
  for (const auto& [a, b] : {std::pair{connector.x.jet(connector.duration_s()), rest.x.jet(0.0)},
                             std::pair{connector.y.jet(connector.duration_s()), rest.y.jet(0.0)}}) {
    for (int d = 0; d <= 4; ++d) EXPECT_NEAR(a[d], b[d], 1e-6 * (1 + std::abs(b[d]))) << d;
  }
}

/// A stop starts at the measured state, ends at rest, keeps the lean limit and is C4 at its junctions.
void expect_stops_at_rest(const CheckedStop& stop, const PlanarState& measured, double lean_limit_rad) {
  ASSERT_EQ(stop.status, RecoveryStatus::kOk);
  ASSERT_FALSE(stop.chain.segments.empty());
  EXPECT_EQ(stop.chain.start_time_s, 0.0);
  const PlanarState start = segment_state(kCmu, stop.chain.segments.front(), 0.0);
  for (int axis = 0; axis < 2; ++axis) {
    EXPECT_NEAR(start[axis].x_m, measured[axis].x_m, 1e-9);
    EXPECT_NEAR(start[axis].v_mps, measured[axis].v_mps, 1e-9);
    EXPECT_NEAR(start[axis].lean_rad, measured[axis].lean_rad, 1e-9);
    EXPECT_NEAR(start[axis].lean_rate_radps, measured[axis].lean_rate_radps, 1e-9);
  }
  const PlanarSegment& last = stop.chain.segments.back();
  const PlanarState end = segment_state(kCmu, last, last.duration_s());
  for (int axis = 0; axis < 2; ++axis) {
    EXPECT_NEAR(end[axis].v_mps, 0.0, 1e-9);
    EXPECT_NEAR(end[axis].lean_rad, 0.0, 1e-9);
    EXPECT_NEAR(end[axis].lean_rate_radps, 0.0, 1e-9);
  }
  for (std::size_t i = 1; i < stop.chain.segments.size(); ++i) {
    const PlanarSegment &a = stop.chain.segments[i - 1], &b = stop.chain.segments[i];
    for (const auto& [before, after] :
         {std::pair{a.x.jet(a.duration_s()), b.x.jet(0.0)}, std::pair{a.y.jet(a.duration_s()), b.y.jet(0.0)}}) {
      for (int d = 0; d <= 4; ++d) EXPECT_NEAR(before[d], after[d], 1e-6 * (1 + std::abs(after[d]))) << d;
    }
  }
  EXPECT_LE(max_combined_lean_rad(stop.chain, kCmu.gravity_mps2), lean_limit_rad * (1 + 1e-6));
}

TEST(MapCheckedStop, MovingTowardAWallItStopsClearOfIt) {
  const OccupancyGrid grid = test::walled_room();  // a wall at x = 5.9 to 6.1 m from y = 0 to 5 m
  const ClearanceField field(grid);
  // 0.6 m/s toward the wall, 0.45 m from touching it: the stop at the normal limit runs into it.
  const AxisState x{5.9 - kRobot.footprint_radius_m - 0.45, 0.6, 0.0, 0.0, 0.0}, y{2.5, 0.0, 0.0, 0.0, 0.0};
  const StoppingTrajectory straight =
      stopping_trajectory(kCmu, PlanarState{x, y}, kRobot.lean_limit_rad, kRobot.lean_limit_rad);
  ASSERT_EQ(straight.status, SolveStatus::kOk);
  ASSERT_FALSE(check_collision(field, Chain{{straight.segment}, 0.0}, kCmu, kRobot.footprint_radius_m).collision_free);
  const CheckedStop stop =
      map_checked_stop(kCmu, PlanningMap(field, kRobot.footprint_radius_m), {x, y}, limits_of(kRobot));
  ASSERT_EQ(stop.status, RecoveryStatus::kOk);
  EXPECT_TRUE(stop.emergency);
  expect_stops_at_rest(stop, {x, y}, limits_of(kRobot).emergency_plan_lean_rad());
  for (const auto& s : sample_trajectory(kCmu, stop.chain, 0.01)) {
    ASSERT_TRUE(test::footprint_clear(grid, s.x.x_m, s.y.x_m, kRobot.footprint_radius_m)) << s.t_s;
  }
}

TEST(MapCheckedStop, WhenNoStopKeepsTheMarginOneClearOfTheBareFootprintIsTaken) {
  // A pillar 0.4 m square at (6, 2.5) in an open room, approached at 1 m/s on a line 0.35 m beside its
  // centre (the footprint overlaps it by 0.1 m) from a range of distances, on a planning map whose
  // footprint holds a 0.5 m margin.
  OccupancyGrid grid = test::free_grid(240, 100, 0.05);
  for (int ix = 116; ix < 124; ++ix) {
    for (int iy = 46; iy < 54; ++iy) grid.at(ix, iy) = Cell::kOccupied;
  }
  const ClearanceField field(grid);
  const double bare = kRobot.footprint_radius_m;
  const PlanningMap with_margin(field, bare + 0.5);
  const double emergency = limits_of(kRobot).emergency_plan_lean_rad();
  const auto bare_clear = [&](const CheckedStop& stop) {
    return stop.status == RecoveryStatus::kOk && check_collision(field, stop.chain, kCmu, bare).collision_free;
  };
  int rescued = 0;
  for (double d = 0.6; d < 1.4; d += 0.02) {
    const PlanarState moving{{5.8 - bare - d, 1.0, 0.0, 0.0, 0.0}, {2.85, 0.0, 0.0, 0.0, 0.0}};
    const CheckedStop margin_only = map_checked_stop(kCmu, with_margin, moving, limits_of(kRobot));
    const CheckedStop stop = map_checked_stop(kCmu, with_margin, moving, limits_of(kRobot), bare);
    ASSERT_EQ(stop.status, RecoveryStatus::kOk) << d;
    // Never worse than without the bare pass, and better where the margin leaves only a contact.
    if (bare_clear(margin_only)) {
      EXPECT_TRUE(bare_clear(stop)) << d;
    }
    if (!bare_clear(margin_only) && bare_clear(stop)) ++rescued;
    if (!bare_clear(stop)) continue;
    expect_stops_at_rest(stop, moving, emergency);
    for (const auto& s : sample_trajectory(kCmu, stop.chain, 0.01)) {
      ASSERT_TRUE(test::footprint_clear(grid, s.x.x_m, s.y.x_m, bare)) << d << " " << s.t_s;
    }
  }
  EXPECT_GT(rescued, 0);
}

/// The map-checked stop from `moving` (bare footprint, no margin) and whether it and the straight
/// emergency stop clear the map. A stop that clears must end at rest within the limit with its
/// footprint clear of the grid at every sample; one that does not must be no worse than the straight.
struct StopOutcome {
  CheckedStop stop;
  bool clear = false, straight_clear = false;
};
StopOutcome checked_stop_from(const OccupancyGrid& grid, const ClearanceField& field, const PlanarState& moving) {
  const double bare = kRobot.footprint_radius_m, emergency = limits_of(kRobot).emergency_plan_lean_rad();
  StopOutcome out;
  const StoppingTrajectory straight = stopping_trajectory(kCmu, moving, emergency, emergency);
  EXPECT_EQ(straight.status, SolveStatus::kOk);
  out.straight_clear = check_collision(field, Chain{{straight.segment}, 0.0}, kCmu, bare).collision_free;
  out.stop = map_checked_stop(kCmu, PlanningMap(field, bare), moving, limits_of(kRobot));
  out.clear =
      out.stop.status == RecoveryStatus::kOk && check_collision(field, out.stop.chain, kCmu, bare).collision_free;
  if (!out.clear) {
    EXPECT_FALSE(out.straight_clear);  // never worse than the straight stop
    return out;
  }
  expect_stops_at_rest(out.stop, moving, emergency);
  for (const auto& s : sample_trajectory(kCmu, out.stop.chain, 0.01)) {
    EXPECT_TRUE(test::footprint_clear(grid, s.x.x_m, s.y.x_m, bare)) << s.t_s;
  }
  return out;
}

/// The lean held at a braking stop's junction, as an angle from +x, degrees.
double held_lean_deg(const CheckedStop& stop) {
  const PlanarSegment& ramp = stop.chain.segments.front();
  const PlanarState held = segment_state(kCmu, ramp, ramp.duration_s());
  return std::atan2(held.y.lean_rad, held.x.lean_rad) * 180.0 / M_PI;
}

TEST(MapCheckedStop, WhereEveryOneSegmentStopTouchesAWallABrakingStopClearsIt) {
  // Straight at the long wall of the walled room at 0.5 m/s, from a range of distances: no swerve
  // helps (the wall is long), so where the straight emergency stop touches it, only braking, with
  // the lean held near the emergency limit, can stop short of it.
  const OccupancyGrid grid = test::walled_room();  // a wall at x = 5.9 to 6.1 m from y = 0 to 5 m
  const ClearanceField field(grid);
  int rescued = 0;
  for (double d = 0.02; d < 0.4; d += 0.01) {
    const PlanarState moving{{5.9 - kRobot.footprint_radius_m - d, 0.5, 0.0, 0.0, 0.0}, {2.5, 0.0, 0.0, 0.0, 0.0}};
    SCOPED_TRACE(d);
    const StopOutcome o = checked_stop_from(grid, field, moving);
    if (!o.clear || o.straight_clear) continue;
    ++rescued;
    ASSERT_EQ(o.stop.chain.segments.size(), 2u);
    // Straight at a long wall, braking straight back clears first: the lean is held along -x.
    EXPECT_NEAR(std::abs(held_lean_deg(o.stop)), 180.0, 1e-6);
  }
  // From 0.5 m/s upright the straight stop runs 0.34 m, the shortest braking one 0.25 m: every
  // distance from 0.26 to 0.34 m.
  EXPECT_GE(rescued, 7);
}

TEST(MapCheckedStop, WhereBrakingStraightBackTouchesACornerABrakingStopTurnedOffItSwervesClear) {
  // A box corner just below and ahead of the robot, pushed toward it at 0.4 m/s (the campaign's one
  // contact left, seed 10: a 0.27 m/s push toward a corner 0.17 m off). Braking straight against
  // the motion runs into the corner; with the lean held turned off it (30 or 60 degrees) the stop
  // swerves as the ball slows, and clears.
  OccupancyGrid grid = test::free_grid(120, 120, 0.05);
  for (int ix = 20; ix < 48; ++ix) {
    for (int iy = 20; iy < 48; ++iy) grid.at(ix, iy) = Cell::kOccupied;  // x, y = 1.0 to 2.4 m
  }
  const ClearanceField field(grid);
  int rescued = 0;
  for (int i = 0; i < 75; ++i) {
    const double d = 0.05 + 0.01 * (i % 25), y = 2.4 + 0.05 * (i / 25);  // beside the box's top face
    const PlanarState pushed{{2.4 + kRobot.footprint_radius_m + d, -0.4, 0.0, 0.0, 0.0}, {y, 0.0, 0.0, 0.0, 0.0}};
    SCOPED_TRACE(testing::Message() << d << " " << y);
    const StopOutcome o = checked_stop_from(grid, field, pushed);
    if (!o.clear || o.straight_clear || o.stop.chain.segments.size() != 2) continue;
    // The lean held at the junction: turned off straight against the motion (+x).
    if (std::abs(held_lean_deg(o.stop)) > 20.0) ++rescued;
  }
  EXPECT_GE(rescued, 4);  // 0.16-0.20 m off the box, where every stop straight back touches
}

TEST(MapCheckedStop, WithATrackingMarginTheBareFootprintsBrakingStopIsTheLastResort) {
  // The same wall with a planning footprint 0.1 m wider than the robot: where no stop keeps that
  // margin, the braking stops are checked again for the bare footprint, and the one taken must keep
  // the bare footprint clear where the one-segment stops cannot.
  const OccupancyGrid grid = test::walled_room();
  const ClearanceField field(grid);
  const double bare = kRobot.footprint_radius_m, emergency = limits_of(kRobot).emergency_plan_lean_rad();
  const PlanningMap with_margin(field, bare + 0.1);
  int rescued = 0;
  for (double d = 0.2; d < 0.4; d += 0.01) {
    const PlanarState moving{{5.9 - bare - d, 0.5, 0.0, 0.0, 0.0}, {2.5, 0.0, 0.0, 0.0, 0.0}};
    const CheckedStop stop = map_checked_stop(kCmu, with_margin, moving, limits_of(kRobot), bare);
    ASSERT_EQ(stop.status, RecoveryStatus::kOk) << d;
    const bool keeps_margin = check_collision(field, stop.chain, kCmu, bare + 0.1).collision_free;
    const bool bare_clear = check_collision(field, stop.chain, kCmu, bare).collision_free;
    if (d > 0.26) {
      EXPECT_TRUE(bare_clear) << d;  // a braking stop clears the bare footprint from 0.26 m
    }
    if (!bare_clear) continue;
    expect_stops_at_rest(stop, moving, emergency);
    if (!keeps_margin && stop.chain.segments.size() == 2) ++rescued;
  }
  EXPECT_GE(rescued, 5);  // from 0.26 m to the 0.36 m where the braking stops keep the margin
}

}  // namespace
}  // namespace flatnav
