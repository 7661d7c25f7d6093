#pragma once
// Shared by the planner tests: the robot, the default library, a walled room, and the check of a
// plan against the map and the equations, independent of the planner's own checks.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "../maps/maps_test_support.hpp"
#include "flatnav/io/primitive_library_yaml.hpp"
#include "flatnav/planner/lattice_planner.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav::test {

inline const RobotModel kRobot;
inline const FlatConstants kCmu = flat_constants(kRobot);

/// A deadline no test's search meets, even ten times slower under a sanitizer: a test of what a
/// search finds (ended by an expansion cap) must not turn on how fast the machine is.
inline constexpr double kUnhurriedBudgetMs = 600000.0;

inline const PrimitiveLibrary& library() {
  static const PrimitiveLibrary lib = generate_library(kCmu, default_lattice(kRobot));
  return lib;
}

/// 12 m x 8 m room at 5 cm with a wall from y = 0 to y = 5 at x = 6 m: the path must go around it.
inline OccupancyGrid walled_room() {
  OccupancyGrid g = free_grid(240, 160, 0.05);
  for (int iy = 0; iy < 100; ++iy)
    for (int ix = 118; ix < 122; ++ix) g.at(ix, iy) = Cell::kOccupied;
  return g;
}

/// Independent of the planner's clearance field: no occupied cell (or the map's outside) within the footprint.
inline bool footprint_clear(const OccupancyGrid& g, double x, double y, double radius) {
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

/// Start and goal states, lean and speed limits, footprint clearance and internal dynamics.
inline void expect_valid_plan(const OccupancyGrid& grid, const PlanResult& plan, const std::array<double, 2>& start,
                              const std::array<double, 2>& goal, const std::array<double, 2>& goal_velocity = {0, 0}) {
  ASSERT_EQ(plan.status, PlanStatus::kOk) << to_string(plan.status);
  const auto samples = sample_trajectory(kCmu, plan.chain, 0.01);
  EXPECT_NEAR(samples.front().x.x_m, start[0], 1e-9);
  EXPECT_NEAR(samples.front().y.x_m, start[1], 1e-9);
  EXPECT_NEAR(samples.back().x.x_m, goal[0], 1e-8);
  EXPECT_NEAR(samples.back().y.x_m, goal[1], 1e-8);
  EXPECT_NEAR(samples.back().x.v_mps, goal_velocity[0], 1e-8);
  EXPECT_NEAR(samples.back().y.v_mps, goal_velocity[1], 1e-8);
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
      EXPECT_LT(internal_dynamics_residual(kCmu, state_at, 0.02, seg.duration_s() - 0.02, 0.1, 2e-3), 1e-7);
    }
  }
}

}  // namespace flatnav::test
