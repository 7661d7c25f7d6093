#include <gtest/gtest.h>

#include <cmath>

#include "flatnav/maps/io/map_readers.hpp"
#include "flatnav/planner/lattice_planner.hpp"
#include "flatnav/primitives/io/primitive_library_yaml.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"
#include "../maps/maps_test_support.hpp"

namespace flatnav {
namespace {

const RobotModel kRobot;
const FlatConstants kCmu = flat_constants(kRobot);

const PrimitiveLibrary& library() {
  static const PrimitiveLibrary lib = generate_library(kCmu, default_lattice(kRobot));
  return lib;
}

/// 12 m x 8 m room at 5 cm with a wall from y = 0 to y = 5 at x = 6 m: the path must go around it.
OccupancyGrid walled_room() {
  OccupancyGrid g = test::free_grid(240, 160, 0.05);
  for (int iy = 0; iy < 100; ++iy)
    for (int ix = 118; ix < 122; ++ix) g.at(ix, iy) = Cell::kOccupied;
  return g;
}

/// Independent of the planner's clearance field: no occupied cell (or the map's outside) within the footprint.
bool footprint_clear(const OccupancyGrid& g, double x, double y, double radius) {
  const CellIndex lo = g.cell_of(x - radius, y - radius), hi = g.cell_of(x + radius, y + radius);
  if (!g.contains(lo.ix, lo.iy) || !g.contains(hi.ix, hi.iy)) return false;
  for (int iy = lo.iy; iy <= hi.iy; ++iy) {
    for (int ix = lo.ix; ix <= hi.ix; ++ix) {
      if (g.at(ix, iy) == Cell::kFree) continue;
      const double x0 = g.origin_x_m + ix * g.resolution_m, y0 = g.origin_y_m + iy * g.resolution_m;
      const double dx = std::max({x0 - x, 0.0, x - x0 - g.resolution_m});
      const double dy = std::max({y0 - y, 0.0, y - y0 - g.resolution_m});
      if (std::hypot(dx, dy) < radius) return false;
    }
  }
  return true;
}

void expect_valid_plan(const OccupancyGrid& grid, const PlanResult& plan, const std::array<double, 2>& start,
                       const std::array<double, 2>& goal) {
  ASSERT_EQ(plan.status, PlanStatus::kOk) << to_string(plan.status);
  const auto samples = sample_trajectory(kCmu, plan.chain, 0.01);
  EXPECT_NEAR(samples.front().x.x_m, start[0], 1e-9);
  EXPECT_NEAR(samples.front().y.x_m, start[1], 1e-9);
  EXPECT_NEAR(samples.back().x.x_m, goal[0], 1e-8);
  EXPECT_NEAR(samples.back().y.x_m, goal[1], 1e-8);
  EXPECT_NEAR(std::hypot(samples.back().x.v_mps, samples.back().y.v_mps), 0.0, 1e-8);
  EXPECT_NEAR(std::hypot(samples.back().x.lean_rad, samples.back().y.lean_rad), 0.0, 1e-10);
  for (const auto& s : samples) {
    ASSERT_LE(std::hypot(s.x.lean_rad, s.y.lean_rad), kRobot.lean_limit_rad * (1 + 1e-6)) << s.t_s;
    ASSERT_LE(std::hypot(s.x.v_mps, s.y.v_mps), kRobot.speed_limit_mps * (1 + 1e-5)) << s.t_s;
    ASSERT_TRUE(footprint_clear(grid, s.x.x_m, s.y.x_m, kRobot.footprint_radius_m)) << "t " << s.t_s;
  }
  // Internal dynamics on every segment, reconstructed from the output states.
  for (const PlanarSegment& seg : plan.chain.segments) {
    auto state_at = [&](double t) { return from_flat(kCmu, seg.x.jet(t)); };
    if (seg.duration_s() > 0.1) {
      EXPECT_LT(test::internal_dynamics_residual(kCmu, state_at, 0.02, seg.duration_s() - 0.02, 0.1, 2e-3), 1e-7);
    }
  }
}

TEST(LatticePlanner, GoesAroundAWallAndMeetsEveryCondition) {
  const OccupancyGrid grid = walled_room();
  const ClearanceField field(grid);
  const std::array<double, 2> start{2.0, 2.0}, goal{10.0, 2.0};
  const PlanResult plan = plan_on_lattice(kCmu, kRobot, field, library(), {start[0], 0, 0, 0, 0},
                                          {start[1], 0, 0, 0, 0}, goal);
  expect_valid_plan(grid, plan, start, goal);
  double top = 0.0;
  for (const auto& s : sample_trajectory(kCmu, plan.chain, 0.05)) top = std::max(top, s.y.x_m);
  EXPECT_GT(top, 5.0 + kRobot.footprint_radius_m);  // it went over the wall's end
}

TEST(LatticePlanner, PlansOnTheRealDepotMap) {
  const std::string depot = test::shared_map("depot.yaml");
  if (depot.empty()) GTEST_SKIP() << "../shared/maps not present";
  const OccupancyGrid grid = read_map_server(depot);
  const ClearanceField field(grid);
  const std::array<double, 2> start{2.53, 2.01}, goal{25.0, 7.3};
  const PlanResult plan = plan_on_lattice(kCmu, kRobot, field, library(), {start[0], 0, 0, 0, 0},
                                          {start[1], 0, 0, 0, 0}, goal);
  expect_valid_plan(grid, plan, start, goal);
}

TEST(LatticePlanner, ReportsGoalsInObstaclesAndUnreachableGoalsQuickly) {
  OccupancyGrid grid = walled_room();
  // Close the wall all the way up: the right half is sealed off.
  for (int iy = 0; iy < grid.height; ++iy)
    for (int ix = 118; ix < 122; ++ix) grid.at(ix, iy) = Cell::kOccupied;
  const ClearanceField field(grid);
  EXPECT_EQ(plan_on_lattice(kCmu, kRobot, field, library(), {2, 0, 0, 0, 0}, {2, 0, 0, 0, 0}, {6.0, 2.0}).status,
            PlanStatus::kGoalInCollision);
  EXPECT_EQ(plan_on_lattice(kCmu, kRobot, field, library(), {6.0, 0, 0, 0, 0}, {2, 0, 0, 0, 0}, {2.0, 2.0}).status,
            PlanStatus::kStartInCollision);
  const PlanResult sealed =
      plan_on_lattice(kCmu, kRobot, field, library(), {2, 0, 0, 0, 0}, {2, 0, 0, 0, 0}, {10.0, 2.0});
  EXPECT_EQ(sealed.status, PlanStatus::kGoalUnreachable);
  EXPECT_LT(sealed.planning_time_ms, 1000.0);
}

TEST(LatticePlanner, ABudgetStopsTheSearch) {
  const OccupancyGrid grid = walled_room();
  const ClearanceField field(grid);
  PlannerOptions options;
  options.max_expansions = 3;
  const PlanResult r =
      plan_on_lattice(kCmu, kRobot, field, library(), {2, 0, 0, 0, 0}, {2, 0, 0, 0, 0}, {10.0, 2.0}, options);
  EXPECT_EQ(r.status, PlanStatus::kBudgetExhausted);
}

TEST(LatticePlanner, AMovingStartIsConnectedByARegeneratedSegment) {
  const OccupancyGrid grid = walled_room();
  const ClearanceField field(grid);
  const AxisState sx{2.0, 0.4, 0.01, 0.0, 0.0}, sy{3.0, 0.0, 0.0, 0.0, 0.0};
  const PlanResult plan = plan_on_lattice(kCmu, kRobot, field, library(), sx, sy, {4.0, 6.5});
  ASSERT_EQ(plan.status, PlanStatus::kOk) << to_string(plan.status);
  const AxisState first = from_flat(kCmu, plan.chain.segments.front().x.jet(0.0));
  EXPECT_NEAR(first.v_mps, 0.4, 1e-9);
  EXPECT_NEAR(first.lean_rad, 0.01, 1e-12);
}

}  // namespace
}  // namespace flatnav
