// The trajectory builder on its own: keyframes in, one checked chain out.

#include "flatnav/planner/trajectory_builder.hpp"

#include "planner_test_support.hpp"

namespace flatnav::test {
namespace {

/// Start at rest at `a`, waypoints in between, rest at `b`, on the field.
TrajectoryBuildRequest request_between(const std::array<double, 2>& a, const std::vector<std::array<double, 2>>& waypoints,
                                       const std::array<double, 2>& b) {
  TrajectoryBuildRequest request;
  request.start = {{a[0], 0, 0, 0, 0}, {a[1], 0, 0, 0, 0}};
  for (const auto& w : waypoints) request.waypoints.push_back({w, {0.0, 0.0}});
  request.goal_m = b;
  request.limits = {kRobot.lean_limit_rad, kRobot.speed_limit_mps};
  return request;
}

TEST(TrajectoryBuilder, DividingLongOpenIntervalsMakesAFasterValidChain) {
  const OccupancyGrid grid = free_grid(300, 100, 0.05);  // 15 m x 5 m, empty
  const ClearanceField field(grid);
  const PlanningMap map(field, kRobot.footprint_radius_m);
  const std::array<double, 2> a{1.0, 2.5}, b{14.0, 2.5};
  TrajectoryBuildRequest request = request_between(a, {{5.0, 2.5}, {10.0, 2.5}}, b);
  request.keyframe_spacing_m = 0.0;
  const TrajectoryBuild sparse = build_trajectory(kCmu, map, request);
  request.keyframe_spacing_m = 1.25;
  const TrajectoryBuild dense = build_trajectory(kCmu, map, request);
  ASSERT_TRUE(sparse.status == PlanStatus::kOk && dense.status == PlanStatus::kOk);
  EXPECT_EQ(sparse.chain.segments.size(), 3u);
  EXPECT_GE(dense.chain.segments.size(), 11u);  // 13 m in pieces of at most 1.25 m
  EXPECT_LT(dense.chain.duration_s(), 0.95 * sparse.chain.duration_s());
  PlanResult plan;
  plan.status = PlanStatus::kOk;
  plan.chain = dense.chain;
  expect_valid_plan(grid, plan, a, b);
}

TEST(TrajectoryBuilder, IntervalsWithoutRoomAreNotDivided) {
  // A corridor 0.7 m wide: the footprint (0.25 m) has 0.1 m on each side, less than the room asked for.
  OccupancyGrid grid = free_grid(200, 60, 0.05);
  for (int ix = 0; ix < 200; ++ix) {
    for (int iy = 0; iy < 60; ++iy) {
      if (iy < 23 || iy >= 37) grid.at(ix, iy) = Cell::kOccupied;
    }
  }
  const ClearanceField field(grid);
  const PlanningMap map(field, kRobot.footprint_radius_m);
  const std::array<double, 2> a{1.0, 1.5}, b{9.0, 1.5};
  TrajectoryBuildRequest request = request_between(a, {{5.0, 1.5}}, b);
  request.keyframe_spacing_m = 1.25;
  const TrajectoryBuild built = build_trajectory(kCmu, map, request);
  ASSERT_EQ(built.status, PlanStatus::kOk);
  EXPECT_EQ(built.chain.segments.size(), 2u);
  PlanResult plan;
  plan.status = PlanStatus::kOk;
  plan.chain = built.chain;
  expect_valid_plan(grid, plan, a, b);
}

}  // namespace
}  // namespace flatnav::test
