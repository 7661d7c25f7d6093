// The trajectory builder on its own: keyframes in, one checked chain out.

#include "flatnav/planner/trajectory_builder.hpp"

#include "planner_test_support.hpp"

namespace flatnav::test {
namespace {

/// Start at rest at `a`, waypoints in between, rest at `b`, on the field.
TrajectoryBuildRequest request_between(const std::array<double, 2>& a,
                                       const std::vector<std::array<double, 2>>& waypoints,
                                       const std::array<double, 2>& b) {
  TrajectoryBuildRequest request;
  request.start = {{a[0], 0, 0, 0, 0}, {a[1], 0, 0, 0, 0}};
  for (const auto& w : waypoints) request.waypoints.push_back({w, {0.0, 0.0}});
  request.goal_m = b;
  request.limits = {kRobot.lean_limit_rad, kRobot.speed_limit_mps};
  return request;
}

/// The chain checked from outside as a plan from a to b on the grid (limits, clearance, dynamics).
void expect_valid_chain(const OccupancyGrid& grid, const Chain& chain, const std::array<double, 2>& a,
                        const std::array<double, 2>& b) {
  PlanResult plan;
  plan.status = PlanStatus::kOk;
  plan.chain = chain;
  expect_valid_plan(grid, plan, a, b);
}

/// Marks the cells [ix0, ix1) x [iy0, iy1) occupied.
void add_wall(OccupancyGrid& grid, int ix0, int ix1, int iy0, int iy1) {
  for (int ix = ix0; ix < ix1; ++ix) {
    for (int iy = iy0; iy < iy1; ++iy) grid.at(ix, iy) = Cell::kOccupied;
  }
}

/// An empty 15 m x 5 m floor with its clearance field and planning map (each refers to the one
/// before it, so the floor is built in place and not copied).
struct OpenFloor {
  OccupancyGrid grid = free_grid(300, 100, 0.05);
  ClearanceField field{grid};
  PlanningMap map{field, kRobot.footprint_radius_m};
};

TEST(TrajectoryBuilder, DividingLongOpenIntervalsMakesAFasterValidChain) {
  const OpenFloor world;
  const OccupancyGrid& grid = world.grid;
  const PlanningMap& map = world.map;
  const std::array<double, 2> a{1.0, 2.5}, b{14.0, 2.5};
  TrajectoryBuildRequest request = request_between(a, {{5.0, 2.5}, {10.0, 2.5}}, b);
  request.ramp_keyframes = false, request.pull_waypoints = false;  // the division alone
  request.keyframe_spacing_m = 0.0;
  const TrajectoryBuild sparse = build_trajectory(kCmu, map, request);
  request.keyframe_spacing_m = 1.25;
  const TrajectoryBuild dense = build_trajectory(kCmu, map, request);
  ASSERT_TRUE(sparse.status == PlanStatus::kOk && dense.status == PlanStatus::kOk);
  EXPECT_EQ(sparse.chain.segments.size(), 3u);
  EXPECT_GE(dense.chain.segments.size(), 11u);  // 13 m in pieces of at most 1.25 m
  EXPECT_LT(dense.chain.duration_s(), 0.95 * sparse.chain.duration_s());
  expect_valid_chain(grid, dense.chain, a, b);
}

TEST(TrajectoryBuilder, IntervalsWithoutRoomAreNotDivided) {
  // A corridor 0.7 m wide: the footprint (0.25 m) has 0.1 m on each side, less than the room that
  // division (0.15 m) and ramp keyframes (0.2 m) ask for.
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
  request.pull_waypoints = false;
  const TrajectoryBuild built = build_trajectory(kCmu, map, request);
  ASSERT_EQ(built.status, PlanStatus::kOk);
  EXPECT_EQ(built.chain.segments.size(), 2u);
  expect_valid_chain(grid, built.chain, a, b);
}

/// The largest combined lean of the chain before t_s.
double max_lean_before(const Chain& chain, double t_s) {
  double most = 0.0;
  for (const auto& s : sample_trajectory(kCmu, chain, 0.01)) {
    if (s.t_s <= t_s) most = std::max(most, std::hypot(s.x.lean_rad, s.y.lean_rad));
  }
  return most;
}

TEST(TrajectoryBuilder, RampKeyframesLeanToTheLimitAtOnceWhenStartingAndStopping) {
  const OpenFloor world;
  const OccupancyGrid& grid = world.grid;
  const PlanningMap& map = world.map;
  const std::array<double, 2> a{1.0, 2.5}, b{14.0, 2.5};
  TrajectoryBuildRequest request = request_between(a, {}, b);
  request.keyframe_spacing_m = kDefaultKeyframeSpacing_m;
  request.ramp_keyframes = false;
  const TrajectoryBuild bare = build_trajectory(kCmu, map, request);
  request.ramp_keyframes = true;
  const TrajectoryBuild ramped = build_trajectory(kCmu, map, request);
  ASSERT_TRUE(bare.status == PlanStatus::kOk && ramped.status == PlanStatus::kOk);
  EXPECT_EQ(ramped.chain.segments.size(), bare.chain.segments.size() + 5);  // 3 ramp keyframes a side, one piece fewer
  // With the ramps the start leans near the limit within its first 1.5 s, and the move comes within
  // 15% of the bound (13 m at 1 m/s, accelerating at g tan 5 deg).
  EXPECT_LT(ramped.chain.duration_s(), 0.95 * bare.chain.duration_s());
  EXPECT_GT(max_lean_before(ramped.chain, 1.5), 0.8 * kRobot.lean_limit_rad);
  const double bound_s =
      13.0 / kRobot.speed_limit_mps + kRobot.speed_limit_mps / (kCmu.gravity_mps2 * std::tan(kRobot.lean_limit_rad));
  EXPECT_LT(ramped.chain.duration_s(), 1.15 * bound_s);
  expect_valid_chain(grid, ramped.chain, a, b);
}

TEST(TrajectoryBuilder, WaypointsALineOfSightCanSkipAreLeftOut) {
  // A lattice's keyframes zig-zag about the straight line between its headings.
  const OpenFloor world;
  const OccupancyGrid& grid = world.grid;
  const PlanningMap& map = world.map;
  const std::array<double, 2> a{1.0, 2.5}, b{13.0, 2.5};
  TrajectoryBuildRequest request = request_between(a, {{4.0, 2.7}, {7.0, 2.5}, {10.0, 2.3}}, b);
  request.keyframe_spacing_m = kDefaultKeyframeSpacing_m;  // pulling makes long lines: only with division
  request.pull_waypoints = false;
  const TrajectoryBuild through = build_trajectory(kCmu, map, request);
  request.pull_waypoints = true;
  const TrajectoryBuild pulled = build_trajectory(kCmu, map, request);
  ASSERT_TRUE(through.status == PlanStatus::kOk && pulled.status == PlanStatus::kOk);
  // Pulled, the chain keeps only the middle one (the line from the start to the goal is longer than
  // 8 m), which is on the straight line: it stays on the line, where the other swings 0.2 m off it.
  const auto off_line_m = [](const Chain& chain) {
    double most = 0.0;
    for (const auto& s : sample_trajectory(kCmu, chain, 0.01)) most = std::max(most, std::abs(s.y.x_m - 2.5));
    return most;
  };
  EXPECT_LT(off_line_m(pulled.chain), 0.03);
  EXPECT_GT(off_line_m(through.chain), 0.15);
  expect_valid_chain(grid, pulled.chain, a, b);
}

TEST(TrajectoryBuilder, AWaypointBehindAWallIsKept) {
  // The straight line from start to goal crosses a wall that the waypoint leads around.
  OccupancyGrid grid = free_grid(200, 120, 0.05);  // 10 m x 6 m
  add_wall(grid, 95, 105, 0, 80);                  // up to y = 4 m at x = 5 m
  const ClearanceField field(grid);
  const PlanningMap map(field, kRobot.footprint_radius_m);
  const std::array<double, 2> a{2.0, 1.5}, b{8.0, 1.5};
  TrajectoryBuildRequest request = request_between(a, {{5.0, 5.0}}, b);
  request.keyframe_spacing_m = kDefaultKeyframeSpacing_m;  // pulling on
  const TrajectoryBuild built = build_trajectory(kCmu, map, request);
  ASSERT_EQ(built.status, PlanStatus::kOk);
  double highest_m = 0.0;
  for (const auto& s : sample_trajectory(kCmu, built.chain, 0.01)) highest_m = std::max(highest_m, s.y.x_m);
  EXPECT_GT(highest_m, 4.0);  // over the wall's end, by the waypoint
  expect_valid_chain(grid, built.chain, a, b);
}

TEST(TrajectoryBuilder, BesideAWallTheSearchsFirstSegmentIsKeptAndTheRestSmoothed) {
  // A start 0.26 m from a wall, leaving it: any brisk start swings the ball back into the wall, so
  // the smooth chain keeps touching in its first interval; the search's own (gentle) first segment
  // is kept and the chain goes on from where it ends.
  OccupancyGrid grid = free_grid(200, 100, 0.05);  // 10 m x 5 m
  add_wall(grid, 0, 10, 0, 100);                   // up to x = 0.5 m
  const ClearanceField field(grid);
  const PlanningMap map(field, kRobot.footprint_radius_m);
  const std::array<double, 2> a{0.76, 2.5}, b{9.0, 2.5};
  TrajectoryBuildRequest request = request_between(a, {{2.5, 2.5}, {5.0, 2.5}, {7.5, 2.5}}, b);
  request.keyframe_spacing_m = kDefaultKeyframeSpacing_m;
  request.fallback = rest_to_rest_chain(kCmu, request.limits, request.start, {a, {2.5, 2.5}, {5.0, 2.5}, {7.5, 2.5}, b},
                                        {0.0, 0.0}, &map);
  ASSERT_TRUE(request.fallback.has_value());
  const TrajectoryBuild built = build_trajectory(kCmu, map, request);
  ASSERT_EQ(built.status, PlanStatus::kOk);
  // Three rounds touching beside the wall only, then one for the rest: the strip comes as soon as
  // the end is plainly the trouble, not after every round has failed (seven timings then).
  EXPECT_LE(built.timing_rounds, 4);
  EXPECT_TRUE(built.smoothed);
  ASSERT_GT(built.chain.segments.size(), 1u);
  const PlanarSegment& kept = built.chain.segments.front();
  const PlanarSegment& search = request.fallback->segments.front();
  EXPECT_EQ(kept.duration_s(), search.duration_s());
  EXPECT_EQ(kept.x.coefficients, search.x.coefficients);
  EXPECT_EQ(kept.y.coefficients, search.y.coefficients);
  // The chain goes on from the kept segment's end state: its whole jet is continuous.
  const PlanarSegment& next = built.chain.segments[1];
  for (const auto& [kept_axis, next_axis] : {std::pair{&kept.x, &next.x}, std::pair{&kept.y, &next.y}}) {
    const AxisState end = from_flat(kCmu, kept_axis->jet(kept.duration_s())), on = from_flat(kCmu, next_axis->jet(0.0));
    EXPECT_NEAR(end.x_m, on.x_m, 1e-9);
    EXPECT_NEAR(end.v_mps, on.v_mps, 1e-9);
    EXPECT_NEAR(end.lean_rad, on.lean_rad, 1e-9);
    EXPECT_NEAR(end.lean_rate_radps, on.lean_rate_radps, 1e-7);
    EXPECT_NEAR(end.lean_accel_radps2, on.lean_accel_radps2, 1e-6);
  }
  expect_valid_chain(grid, built.chain, a, b);
}

}  // namespace
}  // namespace flatnav::test
