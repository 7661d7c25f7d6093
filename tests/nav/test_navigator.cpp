// The Navigator on its own, one control step at a time, without the simulation driving it.
#include <gtest/gtest.h>

#include "../planner/planner_test_support.hpp"
#include "flatnav/io/map_readers.hpp"
#include "flatnav/maps/collision.hpp"
#include "flatnav/maps/generated_map.hpp"
#include "flatnav/nav/navigator.hpp"
#include "flatnav/primitives/planar_extrema.hpp"

namespace flatnav {
namespace {

const NavigationWorld& depot() {
  static const NavigationWorld world(test::kRobot, read_map_server(FLATNAV_SOURCE_DIR "/config/maps/depot.yaml"),
                                     test::library());
  return world;
}

PlanarState measured_at(const PlanarState& state) { return {state[0], state[1]}; }

TEST(Navigator, OnThePlanItTracksThePlanWithinTheNormalCommandLimit) {
  Navigator navigator(depot(), {25.0, 7.3}, {});
  ASSERT_EQ(navigator.plan_from_rest({2.5, 2.0}, 0.0).status, PlanStatus::kOk);
  const Reference reference = Reference::from_chain(navigator.plan(), depot().constants());
  for (double t : {0.0, 1.0, 3.5}) {
    const NavigatorStep step = navigator.respond(t, measured_at(reference.at(t)));
    ASSERT_TRUE(step.tracking);
    EXPECT_FALSE(step.replan.has_value());
    EXPECT_FALSE(step.stopping);
    EXPECT_NEAR(step.reference.x.x_m, reference.at(t).x.x_m, 1e-12);
    EXPECT_NEAR(step.reference.y.v_mps, reference.at(t).y.v_mps, 1e-12);
    EXPECT_DOUBLE_EQ(step.lean_command_limit_rad, limits_of(test::kRobot).command_lean_rad());
  }
  EXPECT_FALSE(navigator.arrived(1.0, reference.at(1.0)));
}

TEST(Navigator, APushedStateGetsANewPlanThatStartsThere) {
  Navigator navigator(depot(), {25.0, 7.3}, {});
  ASSERT_EQ(navigator.plan_from_rest({2.5, 2.0}, 0.0).status, PlanStatus::kOk);
  const Reference reference = Reference::from_chain(navigator.plan(), depot().constants());
  PlanarState pushed = reference.at(3.0);
  pushed.y.v_mps -= 0.5;  // pushed sideways
  pushed.y.x_m -= 0.2;
  const NavigatorStep step = navigator.respond(3.0, measured_at(pushed));
  ASSERT_TRUE(step.replan.has_value());
  ASSERT_TRUE(step.replan->ok());
  EXPECT_NE(step.replan->kind, ReplanKind::kSearch);
  // The new reference starts at the measured state, not at the old plan.
  EXPECT_NEAR(step.reference.x.x_m, pushed.x.x_m, 1e-6);
  EXPECT_NEAR(step.reference.y.x_m, pushed.y.x_m, 1e-6);
  EXPECT_NEAR(step.reference.y.v_mps, pushed.y.v_mps, 1e-6);
  // A second step right after does not re-plan again (the navigator waits for the response to act).
  EXPECT_FALSE(navigator.respond(3.002, measured_at(pushed)).replan.has_value());
}

TEST(Navigator, APushIsNoticedTheControlStepItLandsBeforeAnyDrift) {
  // The push's velocity alone is enough: a balancer that lets it carry the robot on for a few control
  // steps (the inverse-dynamics one, campaign seed 10) may leave no clear stop by the time it drifts.
  Navigator navigator(depot(), {25.0, 7.3}, {});
  ASSERT_EQ(navigator.plan_from_rest({2.5, 2.0}, 0.0).status, PlanStatus::kOk);
  const Reference reference = Reference::from_chain(navigator.plan(), depot().constants());
  PlanarState followed = reference.at(3.0);
  followed.x.v_mps += 0.15;  // a tracking error no push makes: not noticed
  EXPECT_FALSE(navigator.respond(3.0, measured_at(followed)).replan.has_value());
  PlanarState pushed = reference.at(3.002);
  pushed.x.v_mps -= 0.17, pushed.y.v_mps -= 0.17;  // 0.24 m/s, the position still on the plan
  const NavigatorStep step = navigator.respond(3.002, measured_at(pushed));
  ASSERT_TRUE(step.replan.has_value());
  EXPECT_TRUE(step.replan->ok());
  EXPECT_NEAR(step.reference.y.v_mps, pushed.y.v_mps, 1e-6);
}

TEST(Navigator, ANewGoalWhileDrivingIsPlannedFromTheMovingState) {
  Navigator first(depot(), {25.0, 7.3}, {});
  ASSERT_EQ(first.plan_from_rest({2.5, 2.0}, 0.0).status, PlanStatus::kOk);
  const PlanarState driving = Reference::from_chain(first.plan(), depot().constants()).at(4.0);
  ASSERT_GT(std::hypot(driving.x.v_mps, driving.y.v_mps), 0.3);
  Navigator second(depot(), {12.0, 10.5}, {});
  const PlanResult r = second.plan_from_state(driving, 4.0);
  ASSERT_TRUE(r.ok());
  // The new plan continues the motion: the whole measured state at its start, not a stop first.
  const Reference reference = Reference::from_chain(second.plan(), depot().constants());
  const PlanarState start = reference.at(4.0);
  for (const auto& [planned, measured] : {std::pair{start.x, driving.x}, std::pair{start.y, driving.y}}) {
    EXPECT_NEAR(planned.x_m, measured.x_m, 1e-6);
    EXPECT_NEAR(planned.v_mps, measured.v_mps, 1e-6);
    EXPECT_NEAR(planned.lean_rad, measured.lean_rad, 1e-6);
    EXPECT_NEAR(planned.lean_rate_radps, measured.lean_rate_radps, 1e-6);
  }
  double slowest_mps = 1e9;
  for (double t = 4.0; t < 5.0; t += 0.01)
    slowest_mps = std::min(slowest_mps, std::hypot(reference.at(t).x.v_mps, reference.at(t).y.v_mps));
  EXPECT_GT(slowest_mps, 0.1);
  const PlanarState end = reference.at(4.0 + r.chain.duration_s());
  EXPECT_NEAR(end.x.x_m, 12.0, 1e-6);
  EXPECT_NEAR(end.y.x_m, 10.5, 1e-6);
  // Nearly at rest it is planned from rest where the robot stands.
  PlanarState creeping = driving;
  creeping.x.v_mps = 0.01, creeping.y.v_mps = 0.0;
  ASSERT_EQ(second.plan_from_state(creeping, 9.0).status, PlanStatus::kOk);
  EXPECT_NEAR(Reference::from_chain(second.plan(), depot().constants()).at(9.0).x.v_mps, 0.0, 1e-9);
}

TEST(Navigator, ACancelledGoalIsNeverTakenOverAndTheRobotStandsWhereItsPlanEnds) {
  NavigatorOptions options;
  options.lockstep = true;  // a search still asked for would be waited for, and so be seen
  Navigator navigator(depot(), {25.0, 7.3}, options);
  ASSERT_EQ(navigator.plan_from_rest({2.5, 2.0}, 0.0).status, PlanStatus::kOk);
  const Reference reference = Reference::from_chain(navigator.plan(), depot().constants());
  const double end_s = reference.end_time_s();
  navigator.request_goal({12.0, 10.5}, measured_at(reference.at(4.0)), 4.0);
  navigator.cancel_goal(measured_at(reference.at(4.0)));
  for (double t = 4.0; t < end_s + 1.0; t += 0.002) {
    const NavigatorStep step = navigator.respond(t, measured_at(reference.at(t)));
    ASSERT_FALSE(step.replan.has_value()) << "t = " << t;
    ASSERT_NEAR(step.reference.x.x_m, reference.at(t).x.x_m, 1e-12) << "t = " << t;
  }
  EXPECT_TRUE(navigator.arrived(end_s + 1.0, reference.at(end_s + 1.0)));
}

TEST(Navigator, AStopBrakesFromTheMeasuredStateWithinTheLimitsAndSearchesNoMore) {
  NavigatorOptions options;
  options.lockstep = true;
  Navigator navigator(depot(), {25.0, 7.3}, options);
  ASSERT_EQ(navigator.plan_from_rest({2.5, 2.0}, 0.0).status, PlanStatus::kOk);
  const PlanarState driving = Reference::from_chain(navigator.plan(), depot().constants()).at(4.0);
  ASSERT_GT(std::hypot(driving.x.v_mps, driving.y.v_mps), 0.3);
  ASSERT_EQ(navigator.stop(4.0, measured_at(driving)), RecoveryStatus::kOk);
  const Reference stop = Reference::from_chain(navigator.plan(), depot().constants());
  EXPECT_NEAR(stop.at(4.0).x.v_mps, driving.x.v_mps, 1e-6);  // from the measured state, no jump
  EXPECT_NEAR(stop.at(4.0).y.x_m, driving.y.x_m, 1e-6);
  const PlanarState end = stop.at(stop.end_time_s());
  EXPECT_LT(std::hypot(end.x.v_mps, end.y.v_mps), 1e-6);
  EXPECT_LE(max_combined_lean_rad(navigator.plan(), test::kRobot.gravity_mps2),
            limits_of(test::kRobot).normal.lean_limit_rad + 1e-9);
  for (double t = 4.0; t < stop.end_time_s() + 2.0; t += 0.002) {
    const NavigatorStep step = navigator.respond(t, measured_at(stop.at(t)));
    ASSERT_FALSE(step.replan.has_value()) << "t = " << t;
    ASSERT_TRUE(step.stopping);
    ASSERT_NEAR(step.reference.x.x_m, stop.at(t).x.x_m, 1e-12);
  }
}

TEST(Navigator, PushedAgainWhileStoppingItStopsAgainFromTheNewStateWithinTheRecoveryCommandLimit) {
  // The first push must need the emergency limit: where that is depends on the plan, so the test
  // looks along it for a moment where this push gets an emergency stop.
  const Limits& limits = depot().limits();
  std::optional<Navigator> navigator;
  NavigatorStep first;
  double t_push_s = 0.0;
  for (double t = 1.0; t < 12.0 && !navigator; t += 0.5) {
    Navigator candidate(depot(), {25.0, 7.3}, {});
    ASSERT_EQ(candidate.plan_from_rest({2.5, 2.0}, 0.0).status, PlanStatus::kOk);
    PlanarState pushed = Reference::from_chain(candidate.plan(), depot().constants()).at(t);
    pushed.x.v_mps += 0.8;  // too fast to rejoin: a stop
    pushed.y.v_mps -= 1.2;
    pushed.y.x_m -= 0.05;
    const NavigatorStep step = candidate.respond(t, measured_at(pushed));
    if (!step.replan || !step.replan->ok() || step.replan->kind != ReplanKind::kStop || !step.replan->emergency) {
      continue;
    }
    navigator.emplace(std::move(candidate));
    first = step;
    t_push_s = t;
  }
  ASSERT_TRUE(navigator.has_value()) << "no moment of the plan where the push needs an emergency stop";
  ASSERT_TRUE(first.stopping);
  // A push this hard needs the emergency limit: the lean command may use the recovery limit.
  EXPECT_DOUBLE_EQ(first.lean_command_limit_rad, limits.recovery_command_lean_rad());
  // Half a second into the stop, pushed back the other way: answered, and still stopping.
  const Reference stop = Reference::from_chain(navigator->plan(), depot().constants());
  PlanarState again = stop.at(t_push_s + 0.5);
  again.y.v_mps += 0.8;
  again.y.x_m += 0.05;
  const NavigatorStep second = navigator->respond(t_push_s + 0.5, measured_at(again));
  ASSERT_TRUE(second.replan.has_value());
  ASSERT_TRUE(second.replan->ok());
  EXPECT_EQ(second.replan->kind, ReplanKind::kStop);  // a new stop, not back onto the first one
  EXPECT_TRUE(second.stopping);
  EXPECT_NEAR(second.reference.y.v_mps, again.y.v_mps, 1e-6);
  // The first stop's emergency window still holds, whatever the second needs; the command stays
  // under the emergency limit itself, with room for the balancer's overshoot.
  EXPECT_DOUBLE_EQ(second.lean_command_limit_rad, limits.recovery_command_lean_rad());
  EXPECT_LT(limits.recovery_command_lean_rad(), limits.emergency_lean_rad);
  // Later in the second stop, still the recovery limit.
  const Reference second_stop = Reference::from_chain(navigator->plan(), depot().constants());
  EXPECT_DOUBLE_EQ(
      navigator->respond(t_push_s + 0.6, measured_at(second_stop.at(t_push_s + 0.6))).lean_command_limit_rad,
      limits.recovery_command_lean_rad());
}

/// From rest at `start` the navigator plans on: a first segment that steps out, clear for the bare
/// footprint, from the exact start, then a plan to the goal that keeps the tracking margin. The plan.
Chain expect_steps_out_and_plans_on(const NavigationWorld& world, const std::array<double, 2>& start,
                                    const std::array<double, 2>& goal) {
  Navigator navigator(world, goal, {});
  EXPECT_EQ(navigator.plan_from_rest(start, 0.0).status, PlanStatus::kOk);
  const Chain plan = navigator.plan();
  if (plan.segments.size() < 2) {
    ADD_FAILURE() << "no step out: " << plan.segments.size() << " segments";
    return plan;
  }
  const Reference reference = Reference::from_chain(plan, world.constants());
  EXPECT_NEAR(reference.at(0.0).x.x_m, start[0], 1e-9);
  EXPECT_NEAR(reference.at(0.0).y.x_m, start[1], 1e-9);
  const PlanarState end = reference.at(plan.duration_s());
  EXPECT_LT(std::hypot(end.x.x_m - goal[0], end.y.x_m - goal[1]), 1e-6);
  EXPECT_TRUE(
      check_collision(world.field(), plan, world.constants(), world.robot().footprint_radius_m()).collision_free);
  // After the step the plan keeps the margin.
  const Chain onward{{plan.segments.begin() + 1, plan.segments.end()}, plan.segments.front().duration_s()};
  EXPECT_TRUE(check_collision(world.field(), onward, world.constants(), world.planning_radius_m()).collision_free);
  return plan;
}

TEST(Navigator, FromRestInsideTheTrackingMarginItStepsOutAndPlansOn) {
  // Where a stop may end: the bare footprint clears the map, the footprint with the margin does not.
  const NavigationWorld& world = depot();
  std::optional<std::array<double, 2>> inside;
  for (double x = 2.5; x < 25.0 && !inside; x += 0.5) {
    for (double y = 0.0; y < 12.0 && !inside; y += 0.01) {
      const double bare = world.robot().footprint_radius_m();
      if (world.field().footprint_free(x, y, bare + 0.03) &&
          !world.field().footprint_free(x, y, world.planning_radius_m())) {
        inside = std::array<double, 2>{x, y};
      }
    }
  }
  ASSERT_TRUE(inside.has_value());
  const std::array<double, 2> goal{25.0, 7.3};
  ASSERT_EQ(plan_on_lattice(world.constants(), world.planning_map(), world.library(),
                            planning_problem(at_rest(*inside), goal))
                .status,
            PlanStatus::kStartInCollision);
  const Chain plan = expect_steps_out_and_plans_on(world, *inside, goal);
  ASSERT_FALSE(plan.segments.empty());
  EXPECT_LE(plan.segments.front().duration_s(), 3.0);
}

TEST(Navigator, FromRestWhereEveryMotionLeavesTheMarginItStepsOutAndPlansOn) {
  // A stop that ends with the footprint and its margin just clear of an obstacle: no motion from there
  // keeps the margin, so the search reports the goal unreachable (campaign seed 7, a pushed LQR trip,
  // used to end there, lost).
  const NavigationWorld world(test::kRobot, generated_room(7), test::library());
  const std::array<double, 2> goal{1.83, 14.0};
  ASSERT_NE(world.planning_map().component(goal[0], goal[1]), 0);
  const OccupancyGrid& grid = world.grid();
  const double margin_edge = world.planning_radius_m();
  std::optional<std::array<double, 2>> boxed_in;
  int tried = 0;
  for (double y = 1.0; y < grid.height * grid.resolution_m - 1.0 && !boxed_in && tried < 40; y += 0.01) {
    for (double x = 1.0; x < grid.width * grid.resolution_m - 1.0 && !boxed_in && tried < 40; x += 0.01) {
      const double px = grid.origin_x_m + x, py = grid.origin_y_m + y;
      const double clearance = world.field().clearance_m(px, py, margin_edge + 0.1);
      if (clearance <= margin_edge || clearance > margin_edge + 0.002) continue;
      ++tried;
      const PlanResult plain = plan_on_lattice(world.constants(), world.planning_map(), world.library(),
                                               planning_problem(at_rest({px, py}), goal), NavigatorOptions{}.planner);
      if (plain.status == PlanStatus::kGoalUnreachable) boxed_in = std::array<double, 2>{px, py};
    }
  }
  ASSERT_TRUE(boxed_in.has_value()) << "no start boxed in by the margin among " << tried;
  (void)expect_steps_out_and_plans_on(world, *boxed_in, goal);
}

TEST(ClosedLoopPlanner, AGridPathThatNeedsManySpeedCapRoundsComesBackSmoothWithinItsBrakingSpeeds) {
  // Campaign seed 11: the lattice stops at its closed-loop cap on this 35 m trip, and the grid path's
  // chain came out clear in every round but too fast beside a shelf. Six rounds of lowering the
  // speed caps were not enough, and the plan fell back to rest-to-rest moves (119 s, and an LQR
  // tracking error of 4.2 cm).
  const NavigationWorld world(test::kRobot, read_map_server(test::data_map("warehouse.yaml")), test::library());
  PlannerOptions options = closed_loop_planner_options(world.robot());
  options.flood_weight = options.heuristic_weight;  // no greedier search: the lattice stops at its cap
  const std::array<double, 2> start{6.107, 20.468}, goal{-11.294, -8.741};
  PlanningProblem problem = planning_problem(at_rest(start), goal);
  problem.termination = navigator_termination();  // the loop's cap
  problem.termination.time_budget_ms = test::kUnhurriedBudgetMs;
  const PlanResult plan = plan_on_lattice(world.constants(), world.planning_map(), world.library(), problem, options);
  ASSERT_EQ(plan.source, KeyframeSource::kGrid);
  ASSERT_TRUE(plan.ok());
  EXPECT_TRUE(plan.smoothed);
  test::expect_valid_plan(world.grid(), plan, start, goal);
  // Each segment no faster than its braking distance allows, measured from outside.
  for (const PlanarSegment& segment : plan.chain.segments) {
    const CollisionReport check =
        check_collision(world.field(), Chain{{segment}, 0.0}, world.constants(), world.planning_radius_m());
    ASSERT_TRUE(check.collision_free);
    const double allowed = std::max(0.3, std::sqrt(2.0 * options.objective.braking_decel_mps2 * check.min_clearance_m));
    EXPECT_LE(max_speed_mps(segment, world.constants()), allowed * 1.001);
  }
}

TEST(ClosedLoopPlanner, TripsFromAroundThatStartAllComeBackSmoothWithinTheirBrakingSpeeds) {
  // The same trip from starts around it: whether the speed rounds converge must not hang on one
  // start (a change of rounding in the collision walk once sent the trip above back unsmoothed).
  const NavigationWorld world(test::kRobot, read_map_server(test::data_map("warehouse.yaml")), test::library());
  PlannerOptions options = closed_loop_planner_options(world.robot());
  options.flood_weight = options.heuristic_weight;
  const std::array<double, 2> goal{-11.294, -8.741};
  int planned = 0;
  for (const double dx : {-0.3, 0.0, 0.3}) {
    for (const double dy : {-0.3, 0.0, 0.3}) {
      const std::array<double, 2> start{6.107 + dx, 20.468 + dy};
      if (!world.field().footprint_free(start[0], start[1], world.planning_radius_m())) continue;
      PlanningProblem problem = planning_problem(at_rest(start), goal);
      problem.termination = navigator_termination();
      problem.termination.time_budget_ms = test::kUnhurriedBudgetMs;
      const PlanResult plan =
          plan_on_lattice(world.constants(), world.planning_map(), world.library(), problem, options);
      ASSERT_TRUE(plan.ok()) << start[0] << ", " << start[1];
      ++planned;
      EXPECT_TRUE(plan.smoothed) << start[0] << ", " << start[1];
      for (const PlanarSegment& segment : plan.chain.segments) {
        const CollisionReport check =
            check_collision(world.field(), Chain{{segment}, 0.0}, world.constants(), world.planning_radius_m());
        ASSERT_TRUE(check.collision_free);
        const double allowed =
            std::max(0.3, std::sqrt(2.0 * options.objective.braking_decel_mps2 * check.min_clearance_m));
        EXPECT_LE(max_speed_mps(segment, world.constants()), allowed * 1.001) << start[0] << ", " << start[1];
      }
    }
  }
  EXPECT_GE(planned, 6);
}

TEST(Navigator, WithoutAPlanItAsksNothing) {
  Navigator navigator(depot(), {25.0, 7.3}, {});
  EXPECT_FALSE(navigator.respond(0.0, measured_at({AxisState{2.5, 0, 0, 0, 0}, AxisState{2.0, 0, 0, 0, 0}})).tracking);
}

TEST(NavigationWorld, BuiltWithAFieldKeptUpToDateItIsTheWorldOfItsGrid) {
  OccupancyGrid grid = read_map_server(FLATNAV_SOURCE_DIR "/config/maps/depot.yaml");
  ClearanceField field(grid);
  for (int ix = 40; ix < 52; ++ix) grid.at(ix, 40) = Cell::kOccupied;  // a wall the map lacked
  std::vector<CellIndex> changed;
  for (int ix = 40; ix < 52; ++ix) changed.push_back({ix, 40});
  field.update(grid, changed);
  const NavigationWorld updated(test::kRobot, grid, std::move(field), test::library());
  const NavigationWorld fresh(test::kRobot, grid, test::library());
  for (int iy = 0; iy < grid.height; ++iy)
    for (int ix = 0; ix < grid.width; ++ix) {
      ASSERT_EQ(updated.field().cell_distance_m(ix, iy), fresh.field().cell_distance_m(ix, iy));
      ASSERT_EQ(updated.planning_map().footprint().component(ix, iy),
                fresh.planning_map().footprint().component(ix, iy));
    }
  OccupancyGrid other = grid;
  other.width -= 1, other.cells.resize(std::size_t(other.width) * other.height);
  EXPECT_THROW(NavigationWorld(test::kRobot, other, ClearanceField(grid), test::library()), std::invalid_argument);
}

}  // namespace
}  // namespace flatnav
