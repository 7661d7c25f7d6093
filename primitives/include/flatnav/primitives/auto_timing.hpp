#pragma once
// Automatic timing of a keyframe chain: given keyframe positions without
// times, choose the segment durations. Two stages:
//  1. minimize  sum_i T_i + w * crackle(T)  over the durations with L-BFGS
//     (NLopt), using the analytic gradient of the optimal crackle (envelope
//     theorem, see crackle_gradient); w balances time against smoothness;
//  2. enforce the combined lean and speed limits: stretch each segment that
//     breaks them and re-solve, then, if needed, stretch the whole chain.
// The limits are met by stage 2, not inside the optimizer.

#include <span>
#include <vector>

#include "flatnav/primitives/chain.hpp"

namespace flatnav {

struct AutoTimingOptions {
  ChainLimits limits;               ///< Lean limit (required) and speed limit (ignored when <= 0).
  double smoothness_weight = 1.0;   ///< Relative: 1 makes the lean-limited rest-to-rest timing optimal under uniform scaling.
  int max_evaluations = 300;        ///< Objective evaluations allowed to the optimizer.
  double min_duration_s = 0.05;     ///< No segment gets shorter.
};

struct AutoTimingResult {
  SolveStatus status = SolveStatus::kInvalidInput;
  ChainSolution solution;           ///< Valid only when status == kOk; starts at keyframes[0].t_s.
  std::vector<double> durations_s;
  std::vector<double> unconstrained_durations_s;  ///< Stage 1's optimum, before the limits were enforced.
  double max_lean_rad = 0.0;
  double max_speed_mps = 0.0;
  int evaluations = 0;              ///< Chain solves the optimizer used.
};

/// Per-segment durations of rest-to-rest motions at the limits: the starting point of the optimization.
[[nodiscard]] std::vector<double> rest_to_rest_durations(const FlatConstants& k, std::span<const Keyframe> keyframes,
                                                         const AutoTimingOptions& options);

/// Chooses durations for keyframes that all fix x and y (their times are ignored,
/// except the first). kInvalidInput when a position is missing or an option is
/// not positive; kLeanLimitUnreachable when a keyframe fixes a lean or speed
/// above its limit; a chain solver status otherwise.
[[nodiscard]] AutoTimingResult auto_time_chain(const FlatConstants& k, std::span<const Keyframe> keyframes,
                                               const AutoTimingOptions& options);

}  // namespace flatnav
