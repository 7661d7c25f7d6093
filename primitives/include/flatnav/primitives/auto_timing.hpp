#pragma once
// Automatic timing of a keyframe chain: given keyframe positions without
// times, choose the segment durations. One optimization, limits inside:
//
//   minimize  sum_i T_i + w * crackle(T)   over the durations,
//   such that the combined lean and the speed are within their limits at samples of every segment,
//
// where crackle(T) is the optimal chain's crackle (its gradient by the envelope theorem, see
// crackle_gradient). Sequential quadratic programming on the log-durations: each step linearizes
// the samples near their segments' peaks, the chain re-optimizing its free jets as the durations
// move (ChainSolver::segment_functions_jacobian), and is kept once an l1 merit falls. The samples
// are held a little inside the limits, and the exact maxima are checked afterwards. The optimizer
// starts from a velocity profile along the keyframe polyline (cruise below the speed limit,
// lean-limited acceleration and turns), or from durations the caller knows to be good.

#include <span>
#include <vector>

#include "flatnav/primitives/chain.hpp"
#include "flatnav/primitives/deadline.hpp"

namespace flatnav {

/// How the durations are optimized.
enum class TimingMethod {
  /// Sequential quadratic programming on the samples linearized near their peaks: the default.
  kSequentialQp,
  /// A penalty on the samples past the limits, minimized by L-BFGS in rounds of a growing weight: the
  /// earlier method, slower, and it stops short of the limits. The closed loop keeps it: its recovery
  /// from pushes is tuned on the slack it leaves (closed_loop_planner_options).
  kPenalty,
};

struct AutoTimingOptions {
  ChainLimits limits;  ///< Lean limit (required) and speed limit (ignored when <= 0).
  TimingMethod method = TimingMethod::kSequentialQp;
  /// Relative weight of the crackle against time: 1 makes the starting timing stationary under
  /// uniform scaling (sum T = 9 w crackle there); smaller is faster, larger smoother.
  double smoothness_weight = 0.1;
  int max_evaluations = 400;  ///< Chain solves allowed to the optimizer.
  /// The optimizer stops once a step changes the durations by less than this share, or once the
  /// samples are within their limits and a step changes the total by less than it: looser is faster.
  double relative_tolerance = 1e-4;
  /// Afterwards, shorten the segments still slower than their own limits require (each by what its
  /// exact lean and speed maxima leave, re-solved, kept while the chain stays within the limits):
  /// time first, whatever the smoothness weight traded for it; a loosely optimized timing recovers
  /// most of what the optimizer left.
  bool shorten_to_limits = false;
  double min_duration_s = 0.05;  ///< No segment gets shorter.
  /// Where the optimizer starts (one per segment, all positive); empty: the velocity profile.
  std::vector<double> initial_durations_s;
  /// Optional speed limits of single segments (one per segment; infinity: none), on top of the
  /// chain's: slower near obstacles, so that a push there has room to be stopped.
  std::vector<double> segment_speed_limits_mps;
  /// Checked at every evaluation: once it passes, the optimizer stops and the result is
  /// kDeadlinePassed (no chain). The finishing stretch, a few chain solves, is not interrupted.
  Deadline deadline;
};

/// The default options with these limits.
[[nodiscard]] inline AutoTimingOptions auto_timing_within(const ChainLimits& limits) {
  AutoTimingOptions options;
  options.limits = limits;
  return options;
}

struct AutoTimingResult {
  SolveStatus status = SolveStatus::kInvalidInput;
  Chain chain;        ///< Valid only when status == kOk; starts at keyframes[0].t_s.
  double cost = 0.0;  ///< Its crackle, summed over both axes and all segments.
  std::vector<double> durations_s;
  std::vector<double> initial_durations_s;  ///< Where the optimizer started.
  double crackle_weight = 0.0;              ///< The w of the objective, s per unit of crackle.
  /// 1 when the optimizer's timing met the limits exactly; otherwise the factor (a few per cent at
  /// most in practice) by which all durations were stretched afterwards to meet them.
  double stretch_factor = 1.0;
  double max_lean_rad = 0.0;
  double max_speed_mps = 0.0;
  int evaluations = 0;  ///< Chain solves the optimizer used.
};

/// Per-segment durations of rest-to-rest motions at the limits: slow, but feasible on its own.
[[nodiscard]] std::vector<double> rest_to_rest_durations(const FlatConstants& k, std::span<const Keyframe> keyframes,
                                                         const AutoTimingOptions& options);

/// The optimizer's default starting point: a speed profile along the keyframe polyline (a cruise
/// just below the speed limit, slower into turns, lean-limited acceleration and braking, the fixed
/// speeds of the keyframes that fix one), each segment's duration its length over its mean speed.
[[nodiscard]] std::vector<double> velocity_profile_durations(const FlatConstants& k,
                                                             std::span<const Keyframe> keyframes,
                                                             const AutoTimingOptions& options);

/// Chooses durations for keyframes that all fix x and y (their times are ignored,
/// except the first). kInvalidInput when a position is missing or an option is
/// not positive; kLeanLimitUnreachable when a keyframe fixes a lean or speed
/// above its limit; kDeadlinePassed when options.deadline passed first; a chain
/// solver status otherwise.
[[nodiscard]] AutoTimingResult auto_time_chain(const FlatConstants& k, std::span<const Keyframe> keyframes,
                                               const AutoTimingOptions& options);

}  // namespace flatnav
