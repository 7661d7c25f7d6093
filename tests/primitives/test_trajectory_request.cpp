// Solving a trajectory request in the library (the CLI only reads it and prints).
#include <gtest/gtest.h>

#include <cmath>

#include "flatnav/primitives/planar_extrema.hpp"
#include "flatnav/primitives/robot_model.hpp"
#include "flatnav/primitives/trajectory_request.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav {
namespace {

const RobotModel kRobot;
const FlatConstants kCmu = flat_constants(kRobot);

Keyframe at_rest(double t_s, double x_m, double y_m) {
  return {t_s, {KeyframeAxis{x_m, 0.0, 0.0, 0.0, 0.0}, KeyframeAxis{y_m, 0.0, 0.0, 0.0, 0.0}}};
}

TEST(TrajectoryRequest, TwoKeyframesWithALeanLimitAreStretchedToIt) {
  TrajectoryRequest request;
  request.lean_limit_rad = 0.05;
  request.keyframes = {at_rest(0.0, 0.0, 0.0), at_rest(1.0, 2.0, 1.0)};  // far too fast in 1 s
  const RequestSolution r = solve_request(kCmu, limits_of(kRobot).normal, request);
  ASSERT_EQ(r.status, SolveStatus::kOk);
  EXPECT_GT(r.stretch_factor, 1.0);
  EXPECT_NEAR(max_combined_lean_rad(r.chain.segments.front(), kCmu.gravity_mps2), 0.05, 1e-6);
  const auto end = sample_trajectory(kCmu, r.chain, 0.01).back();
  EXPECT_NEAR(end.x.x_m, 2.0, 1e-8);
  EXPECT_NEAR(end.y.x_m, 1.0, 1e-8);
}

TEST(TrajectoryRequest, AutoTimeKeepsTheRobotsLimitsAndWithoutALimitTheTimesAreKept) {
  TrajectoryRequest request;
  request.auto_time = true;
  request.keyframes = {at_rest(0.0, 0.0, 0.0), at_rest(0.0, 3.0, 0.0), at_rest(0.0, 3.0, 3.0)};
  const ChainLimits limits = limits_of(kRobot).normal;
  const RequestSolution timed = solve_request(kCmu, limits, request);
  ASSERT_EQ(timed.status, SolveStatus::kOk);
  for (const auto& s : sample_trajectory(kCmu, timed.chain, 0.005)) {
    ASSERT_LE(std::hypot(s.x.lean_rad, s.y.lean_rad), limits.lean_limit_rad * (1 + 1e-6));
    ASSERT_LE(std::hypot(s.x.v_mps, s.y.v_mps), limits.speed_limit_mps * (1 + 1e-6));
  }
  request.auto_time = false;
  request.keyframes = {at_rest(0.0, 0.0, 0.0), at_rest(4.0, 1.0, 0.0), at_rest(9.0, 1.0, 1.0)};
  const RequestSolution fixed = solve_request(kCmu, limits, request);
  ASSERT_EQ(fixed.status, SolveStatus::kOk);
  EXPECT_NEAR(fixed.chain.duration_s(), 9.0, 1e-12);
}

}  // namespace
}  // namespace flatnav
