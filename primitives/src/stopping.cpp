#include "flatnav/primitives/stopping.hpp"

#include "flatnav/primitives/keyframe.hpp"

namespace flatnav {

StoppingTrajectory stopping_trajectory(const FlatConstants& k, const PlanarState& state, double lean_limit_rad,
                                       double emergency_lean_limit_rad, std::optional<double> duration_s,
                                       double shortest_guess_s) {
  const Keyframe now = keyframe_at_state(0.0, state);
  const KeyframeAxis stopped{std::nullopt, 0.0, 0.0, 0.0, 0.0};  // at rest, anywhere
  const PlanarProblem problem = planar_problem(now, Keyframe{1.0, {stopped, stopped}});
  StoppingTrajectory result;
  if (duration_s) {
    const PlanarSolution s = solve_planar(k, problem, *duration_s);
    result.status = s.status;
    result.segment = s.segment;
    return result;
  }
  for (const double limit : {lean_limit_rad, emergency_lean_limit_rad}) {
    const StretchResult r = stretch_to_lean_limit(k, problem, shortest_guess_s, limit);
    if (r.status == SolveStatus::kLeanLimitUnreachable) continue;
    result.status = r.status;
    result.segment = r.segment;
    result.lean_limit_rad = limit;
    result.emergency = limit != lean_limit_rad;
    return result;
  }
  result.status = SolveStatus::kLeanLimitUnreachable;
  return result;
}

}  // namespace flatnav
