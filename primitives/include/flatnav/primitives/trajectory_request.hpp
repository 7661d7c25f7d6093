#pragma once
// A trajectory request solved: keyframes with times (one segment, or a chain),
// optionally stretched to a lean limit, or keyframes whose durations the
// timing optimizer chooses (auto_time). The request's value type lives here;
// reading it from YAML is io/trajectory_request.hpp.

#include <optional>
#include <vector>

#include "flatnav/primitives/chain.hpp"
#include "flatnav/primitives/keyframe.hpp"

namespace flatnav {

struct TrajectoryRequest {
  std::optional<double> lean_limit_rad;  ///< Stretch time until the combined lean stays within it.
  bool auto_time = false;                ///< Choose the durations; keyframe times after the first are ignored.
  std::optional<double> smoothness_weight;
  std::vector<Keyframe> keyframes;
};

struct RequestSolution {
  SolveStatus status = SolveStatus::kInvalidInput;
  Chain chain;  ///< Valid when kOk.
  double stretch_factor = 1.0;
  double solve_time_us = 0.0;  ///< Wall time of the solve alone.
};

/// Solves the request. Two keyframes with times: the single-segment QP (stretched to the request's
/// lean limit when it gives one, as a chain when the speed then binds); more: one chain, stretched
/// as a whole when a lean limit is given; auto_time: durations chosen within the request's lean
/// limit (else robot_limits') and robot_limits' speed limit.
[[nodiscard]] RequestSolution solve_request(const FlatConstants& k, const ChainLimits& robot_limits,
                                            const TrajectoryRequest& request);

}  // namespace flatnav
