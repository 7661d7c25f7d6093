// Time-optimal path parameterization against closed forms: bang-bang and trapezoidal timing on
// straight lines along an axis and on the diagonal (where both axes share the acceleration), the
// speed a curve's curvature allows, and the bound below every plan's own duration on the depot.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "flatnav/io/map_readers.hpp"
#include "flatnav/planner/time_optimal.hpp"
#include "planner_test_support.hpp"

namespace flatnav {
namespace {

using Point = std::array<double, 2>;

constexpr PathTimingLimits kLimits{1.0, 9.81 * std::tan(5.0 * M_PI / 180.0)};

std::vector<PathPoint> line(Point from, Point to, int points = 2001) {
  const double length_m = std::hypot(to[0] - from[0], to[1] - from[1]);
  std::vector<PathPoint> out;
  for (int i = 0; i < points; ++i) {
    const double f = double(i) / (points - 1);
    PathPoint p;
    p.position_m = {from[0] + f * (to[0] - from[0]), from[1] + f * (to[1] - from[1])};
    p.tangent = {(to[0] - from[0]) / length_m, (to[1] - from[1]) / length_m};
    out.push_back(p);
  }
  return out;
}

/// Rest to rest over `length_m` with acceleration `a` and speed cap `v`: trapezoid, or triangle when short.
double bang_bang_s(double length_m, double a, double v) {
  return length_m >= v * v / a ? length_m / v + v / a : 2.0 * std::sqrt(length_m / a);
}

TEST(TimeOptimal, AStraightLineAlongAnAxisIsTheTrapezoidAndAShortOneTheTriangle) {
  for (const double length_m : {0.3, 5.0, 40.0}) {
    const PathTiming t = time_optimal_timing(line({1.0, 2.0}, {1.0 + length_m, 2.0}), kLimits);
    EXPECT_NEAR(t.length_m, length_m, 1e-9);
    EXPECT_NEAR(t.duration_s, bang_bang_s(length_m, kLimits.accel_mps2, kLimits.speed_mps), 2e-3 * t.duration_s)
        << length_m;
    EXPECT_EQ(t.speed_mps.front(), 0.0);
    EXPECT_EQ(t.speed_mps.back(), 0.0);
  }
}

TEST(TimeOptimal, OnTheDiagonalBothAxesShareTheAccelerationAndTheSpeedLimitIsTheNorms) {
  const double length_m = 20.0, side_m = length_m / std::sqrt(2.0);
  const PathTiming t = time_optimal_timing(line({0.0, 0.0}, {side_m, -side_m}), kLimits);
  EXPECT_NEAR(t.duration_s, bang_bang_s(length_m, kLimits.accel_mps2 * std::sqrt(2.0), kLimits.speed_mps),
              2e-3 * t.duration_s);
  EXPECT_LE(*std::max_element(t.speed_mps.begin(), t.speed_mps.end()), kLimits.speed_mps + 1e-12);
}

TEST(TimeOptimal, ACircleIsTakenAtTheSpeedItsCurvatureAllowsWhereTheTangentIsAlongAnAxis) {
  // Radius 1 m: where the tangent is along x the centripetal acceleration is all y's: v <= sqrt(a R).
  const double radius_m = 1.0;
  std::vector<PathPoint> circle;
  for (int i = 0; i <= 16000; ++i) {
    const double phi = 4.0 * M_PI * i / 16000;  // twice round, so the middle turn is at speed
    const double c = std::cos(phi), s = std::sin(phi);
    circle.push_back({{radius_m * c, radius_m * s}, {-s, c}, {-c / radius_m, -s / radius_m}});
  }
  const PathTiming t = time_optimal_timing(circle, kLimits);
  const double v_axis = std::sqrt(kLimits.accel_mps2 * radius_m);
  const std::size_t quarter = t.speed_mps.size() / 16;  // arc length pi R / 4 per eighth of a turn
  // The middle turn, where the tangent is along an axis (phi a multiple of pi / 2):
  for (const std::size_t at : {6 * quarter, 8 * quarter, 10 * quarter})
    EXPECT_NEAR(t.speed_mps[at], v_axis, 0.01 * v_axis) << at;
  // Between them (phi an odd multiple of pi / 4) both axes share the curvature's acceleration: faster.
  for (const std::size_t at : {7 * quarter, 9 * quarter}) {
    EXPECT_GT(t.speed_mps[at], v_axis + 0.03) << at;
    EXPECT_LE(t.speed_mps[at], kLimits.speed_mps) << at;
  }
  EXPECT_GT(t.duration_s, t.length_m / kLimits.speed_mps);
}

TEST(TimeOptimal, IsTheSameBackwardsAndBelowEveryPlansOwnDuration) {
  const OccupancyGrid grid = read_map_server(test::data_map("depot.yaml"));
  const ClearanceField field(grid);
  const PlanningMap map(field, test::kRobot.footprint_radius_m);
  const PathTimingLimits limits{test::kRobot.speed_limit_mps, 9.81 * std::tan(test::kRobot.lean_limit_rad)};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(1.0, grid.width * grid.resolution_m - 1.0);
  std::uniform_real_distribution<double> uy(1.0, grid.height * grid.resolution_m - 1.0);
  int plans = 0;
  for (int attempt = 0; attempt < 40 && plans < 5; ++attempt) {
    const Point a{ux(rng), uy(rng)}, b{ux(rng), uy(rng)};
    if (!field.footprint_free(a[0], a[1], 0.35) || !field.footprint_free(b[0], b[1], 0.35)) continue;
    const PlanResult r = plan_on_lattice(test::kCmu, map, test::library(), planning_problem(at_rest(a), b));
    if (!r.ok()) continue;
    std::vector<PathPoint> path = path_of(test::kCmu, r.chain, 0.005);
    const PathTiming forward = time_optimal_timing(path, limits);
    double length_m = 0.0;  // the ball's path length, from samples every millisecond
    const auto fine = sample_trajectory(test::kCmu, r.chain, 0.001);
    for (std::size_t i = 1; i < fine.size(); ++i)
      length_m += std::hypot(fine[i].x.x_m - fine[i - 1].x.x_m, fine[i].y.x_m - fine[i - 1].y.x_m);
    EXPECT_NEAR(forward.length_m, length_m, 1e-3 * length_m);
    std::reverse(path.begin(), path.end());
    for (PathPoint& p : path) p.tangent = {-p.tangent[0], -p.tangent[1]};  // the same curvature, travelled back
    const PathTiming backward = time_optimal_timing(path, limits);
    EXPECT_NEAR(forward.duration_s, backward.duration_s, 5e-3 * forward.duration_s);
    EXPECT_LT(forward.duration_s, r.chain.duration_s());
    EXPECT_GT(forward.duration_s, 0.5 * r.chain.duration_s());
    ++plans;
  }
  EXPECT_EQ(plans, 5);
}

TEST(TimeOptimal, APathOfNoLengthTakesNoTime) {
  const std::vector<PathPoint> still(5, PathPoint{{1.0, 1.0}, {1.0, 0.0}, {0.0, 0.0}});
  EXPECT_EQ(time_optimal_timing(still, kLimits).duration_s, 0.0);
  EXPECT_EQ(time_optimal_timing(std::span<const PathPoint>{}, kLimits).duration_s, 0.0);
}

}  // namespace
}  // namespace flatnav
