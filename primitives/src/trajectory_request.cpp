#include "flatnav/primitives/trajectory_request.hpp"

#include <chrono>
#include <limits>

#include "flatnav/primitives/auto_timing.hpp"
#include "flatnav/primitives/time_scaling.hpp"

namespace flatnav {
namespace {

using Clock = std::chrono::steady_clock;

double elapsed_us(Clock::time_point start) {
  return std::chrono::duration<double, std::micro>(Clock::now() - start).count();
}

/// More keyframes with times: one chain, stretched as a whole to the request's lean
/// limit and the robot's speed limit when a lean limit is given.
RequestSolution solve_timed_chain(const FlatConstants& k, const ChainLimits& robot, const TrajectoryRequest& request) {
  std::vector<double> durations;
  for (std::size_t i = 1; i < request.keyframes.size(); ++i) {
    durations.push_back(request.keyframes[i].t_s - request.keyframes[i - 1].t_s);
  }
  const auto start = Clock::now();
  RequestSolution solved;
  if (request.lean_limit_rad) {
    ChainStretch r = stretch_chain(k, request.keyframes, durations, {*request.lean_limit_rad, robot.speed_limit_mps});
    solved.status = r.status;
    solved.chain = std::move(r.chain);
    solved.stretch_factor = r.stretch_factor;
  } else {
    ChainSolution r = solve_chain(k, request.keyframes, durations);
    solved.status = r.status;
    solved.chain = std::move(r.chain);
  }
  solved.solve_time_us = elapsed_us(start);
  return solved;
}

/// Two keyframes with times: the single-segment QP, stretched to the lean and speed limits when a
/// lean limit is given (exactly for rest to rest).
RequestSolution solve_two_keyframes(const FlatConstants& k, const ChainLimits& robot,
                                    const TrajectoryRequest& request) {
  const Keyframe& from = request.keyframes.front();
  const Keyframe& to = request.keyframes.back();
  const PlanarProblem problem = planar_problem(from, to);
  const double duration_s = to.t_s - from.t_s;
  const auto start = Clock::now();
  RequestSolution solved;
  if (request.lean_limit_rad) {
    const double speed_limit_mps =
        robot.limits_speed() ? robot.speed_limit_mps : std::numeric_limits<double>::infinity();
    const StretchResult r = stretch_to_limits(k, problem, duration_s, *request.lean_limit_rad, speed_limit_mps);
    solved.status = r.status;
    solved.chain = {{r.segment}, from.t_s};
    solved.stretch_factor = r.stretch_factor;
  } else {
    const PlanarSolution r = solve_planar(k, problem, duration_s);
    solved.status = r.status;
    solved.chain = {{r.segment}, from.t_s};
  }
  solved.solve_time_us = elapsed_us(start);
  return solved;
}

/// auto_time: the durations are chosen within the lean limit (the request's, else the robot's) and the speed limit.
RequestSolution solve_auto_timed(const FlatConstants& k, const ChainLimits& robot, const TrajectoryRequest& request) {
  AutoTimingOptions options =
      auto_timing_within({request.lean_limit_rad.value_or(robot.lean_limit_rad), robot.speed_limit_mps});
  options.smoothness_weight = request.smoothness_weight.value_or(options.smoothness_weight);
  const auto start = Clock::now();
  AutoTimingResult r = auto_time_chain(k, request.keyframes, options);
  RequestSolution solved;
  solved.status = r.status;
  solved.solve_time_us = elapsed_us(start);
  if (r.status == SolveStatus::kOk) {
    solved.chain = std::move(r.chain);
    solved.stretch_factor = r.stretch_factor;
  }
  return solved;
}

}  // namespace

RequestSolution solve_request(const FlatConstants& k, const ChainLimits& robot_limits,
                              const TrajectoryRequest& request) {
  if (request.auto_time) return solve_auto_timed(k, robot_limits, request);
  return request.keyframes.size() == 2 ? solve_two_keyframes(k, robot_limits, request)
                                       : solve_timed_chain(k, robot_limits, request);
}

}  // namespace flatnav
