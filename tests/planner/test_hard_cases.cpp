// The planner where searches flood or give up: a door only just wider than the footprint, a
// U-shaped dead end facing the goal, starts beside the map's edge, rooms joined by doors. Every
// plan is checked from outside against the grid, the limits and the internal dynamics.
#include <gtest/gtest.h>

#include "flatnav/maps/generated_map.hpp"
#include "flatnav/planner/lattice_planner.hpp"
#include "planner_test_support.hpp"

namespace flatnav {
namespace {

using test::expect_valid_plan;
using test::kCmu;
using test::kRobot;
using test::library;

PlanResult plan(const OccupancyGrid& grid, const std::array<double, 2>& start, const std::array<double, 2>& goal,
                const PlannerOptions& options = {}) {
  const ClearanceField field(grid);
  const PlanningMap map(field, kRobot.footprint_radius_m);
  return plan_on_lattice(kCmu, map, library(), planning_problem(at_rest(start), goal), options);
}

/// A 10 m x 6 m room split by a wall at x = 5 m with one door of the given width centred at y = 3 m.
OccupancyGrid room_with_door(double door_m) {
  OccupancyGrid g = test::free_grid(200, 120, 0.05);
  for (int iy = 0; iy < 120; ++iy) {
    const double y = (iy + 0.5) * 0.05;
    if (std::abs(y - 3.0) < 0.5 * door_m) continue;
    for (int ix = 98; ix < 102; ++ix) g.at(ix, iy) = Cell::kOccupied;
  }
  return g;
}

TEST(HardCases, ADoorOnlyJustWiderThanTheFootprintIsPassed) {
  // 0.6 m: 5 cm to spare on each side of the 0.5 m footprint.
  const OccupancyGrid grid = room_with_door(0.6);
  const std::array<double, 2> start{2.0, 1.5}, goal{8.0, 4.5};
  const PlanResult r = plan(grid, start, goal);
  expect_valid_plan(grid, r, start, goal);
}

TEST(HardCases, ADoorNarrowerThanTheFootprintIsReportedUnreachableAtOnce) {
  const OccupancyGrid grid = room_with_door(0.45);
  const PlanResult r = plan(grid, {2.0, 1.5}, {8.0, 4.5});
  EXPECT_EQ(r.status, PlanStatus::kGoalUnreachable);
  EXPECT_EQ(r.expansions, 0);  // from the footprint grid's components, without a search
}

TEST(HardCases, AUShapedDeadEndFacingTheGoalIsGoneAround) {
  // The start sits inside a U open away from the goal: the way out is backwards.
  OccupancyGrid g = test::free_grid(240, 160, 0.05);
  auto block = [&](double x0, double y0, double x1, double y1) {
    for (int iy = int(y0 / 0.05); iy < int(y1 / 0.05); ++iy)
      for (int ix = int(x0 / 0.05); ix < int(x1 / 0.05); ++ix) g.at(ix, iy) = Cell::kOccupied;
  };
  block(6.0, 2.0, 6.2, 6.0);  // the U's bottom, between start and goal
  block(3.0, 2.0, 6.2, 2.2);  // its arms, open toward -x
  block(3.0, 5.8, 6.2, 6.0);
  const std::array<double, 2> start{5.0, 4.0}, goal{10.0, 4.0};
  const PlanResult r = plan(g, start, goal);
  expect_valid_plan(g, r, start, goal);
  double least_x = start[0];
  for (const auto& s : sample_trajectory(kCmu, r.chain, 0.05)) least_x = std::min(least_x, s.x.x_m);
  EXPECT_LT(least_x, 3.0 + kRobot.footprint_radius_m);  // it left the U by its open end
}

TEST(HardCases, AStartBesideTheMapEdgeIsValidAndLeftWithoutAHop) {
  const OccupancyGrid grid = test::free_grid(160, 120, 0.05);
  for (const std::array<double, 2>& start : {std::array<double, 2>{0.26, 3.0}, {4.0, 0.26}, {0.27, 0.27}}) {
    const std::array<double, 2> goal{6.0, 4.0};
    const PlanResult r = plan(grid, start, goal);
    expect_valid_plan(grid, r, start, goal);
    // Straight into the lattice: it never comes back to rest before the goal.
    const auto samples = sample_trajectory(kCmu, r.chain, 0.02);
    bool moving = false;
    for (const auto& s : samples) {
      const double speed = std::hypot(s.x.v_mps, s.y.v_mps);
      const bool near_goal = std::hypot(s.x.x_m - goal[0], s.y.x_m - goal[1]) < 0.3;
      if (speed > 0.2) moving = true;
      if (moving && !near_goal) {
        ASSERT_GT(speed, 0.05) << "a stop at t " << s.t_s << " from " << start[0] << "," << start[1];
      }
    }
  }
}

TEST(HardCases, RoomsJoinedByDoorsArePlannedThroughSeveralDoors) {
  const OccupancyGrid grid = generated_building(5);
  const ClearanceField field(grid);
  const PlanningMap map(field, kRobot.footprint_radius_m);
  // Corner rooms to corner rooms, through several doors.
  const std::array<std::array<double, 2>, 4> corners{{{2.0, 2.0}, {28.0, 2.0}, {28.0, 18.0}, {2.0, 18.0}}};
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const auto& start = corners[i];
    const auto& goal = corners[(i + 2) % corners.size()];
    const PlanResult r = plan_on_lattice(kCmu, map, library(), planning_problem(at_rest(start), goal));
    expect_valid_plan(grid, r, start, goal);
    EXPECT_TRUE(r.smoothed) << i;
  }
}

}  // namespace
}  // namespace flatnav
