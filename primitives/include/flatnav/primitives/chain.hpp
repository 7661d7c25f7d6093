#pragma once
// Keyframe chains: one nonic segment per keyframe interval, sharing the flat-
// output jet (S..S'''') at every junction (C4: lean, lean rate and lean
// acceleration continuous), minimizing the summed crackle. Conditions at each
// keyframe are any subset of position, velocity, lean, lean rate and lean
// acceleration per axis; absent ones are free.
//
// The unknowns are the keyframes' five named quantities (scaled): a nonic is the
// Hermite interpolant of the jets at its two ends, the jets a fixed sparse map of
// the quantities, so C4 holds by construction, a keyframe condition fixes one
// unknown, and the cost is a block-tridiagonal quadratic (5 x 5 blocks, from the
// Hermite tables the build generates as constant data). The solve is a block LDL',
// shared by both axes when they fix the same quantities, in time linear in the
// number of segments; no matrix of the whole chain is ever formed.

#include <memory>
#include <span>
#include <vector>

#include "flatnav/primitives/keyframe.hpp"
#include "flatnav/primitives/limits.hpp"
#include "flatnav/primitives/planar_extrema.hpp"

namespace flatnav {

/// The full state of the robot at one instant of a trajectory.
struct TrajectorySample {
  double t_s = 0.0;
  AxisState x;  ///< Along the world x axis.
  AxisState y;  ///< Along the world y axis.
  double ball_angle_x_rad = 0.0;
  double ball_angle_y_rad = 0.0;
  double torque_x_nm = 0.0;  ///< Eq. 19.
  double torque_y_nm = 0.0;
};

/// Consecutive planar segments; segment i starts where segment i-1 ends. A trajectory on its own
/// clock: segment 0 starts at start_time_s, the last segment ends at end_time_s().
struct Chain {
  std::vector<PlanarSegment> segments;
  double start_time_s = 0.0;

  [[nodiscard]] double duration_s() const;
  [[nodiscard]] double end_time_s() const { return start_time_s + duration_s(); }
  /// The robot's full state at t_s on the chain's clock: per axis position, velocity, lean, lean
  /// rate and lean acceleration, the ball angle and the torque (eq. 19). Before the start it is the
  /// start state, after the end the end state (t_s is clamped). Precondition: at least one segment.
  [[nodiscard]] TrajectorySample value(const FlatConstants& k, double t_s) const;
  /// The same state without the ball angle and the torque (fewer operations, for the control step).
  [[nodiscard]] PlanarState state(const FlatConstants& k, double t_s) const;
  /// Start time of every segment and the end time, size segments + 1.
  [[nodiscard]] std::vector<double> junction_times_s() const;
};

struct ChainSolution {
  SolveStatus status = SolveStatus::kInvalidInput;
  Chain chain;        ///< Valid only when status == kOk.
  double cost = 0.0;  ///< Crackle summed over both axes and all segments.
};

/// The minimum-crackle C4 chain through the keyframes with the given segment
/// durations (size keyframes - 1). The keyframes' own times are ignored except
/// the first, which becomes chain.start_time_s. kInvalidInput for fewer than two
/// keyframes, a wrong number of durations, or a non-positive or non-finite
/// number; kUnderdetermined when the conditions leave a degree <= 4 polynomial
/// free on an axis. (A keyframe cannot contradict itself: its five quantities are independent.)
[[nodiscard]] ChainSolution solve_chain(const FlatConstants& k, std::span<const Keyframe> keyframes,
                                        std::span<const double> durations_s);

/// Partial derivatives of a scalar function F of a chain: with respect to each segment's unit-time
/// coefficients (per axis, x then y) with its duration held, and to each duration with the
/// coefficients held.
struct ChainFunctionGradient {
  std::vector<std::array<Coefficients, 2>> d_coefficients;
  std::vector<double> d_duration_s;
};

/// The same for a function of one segment only: its partials with respect to that segment's
/// unit-time coefficients (x then y) and to its duration.
struct SegmentFunctionGradient {
  std::size_t segment = 0;
  std::array<Coefficients, 2> d_coefficients{};
  double d_duration_s = 0.0;
};

/// The same solve keeping its workspace between calls, for callers that solve
/// many chains (the planner, the timing optimizer): after the first call of a
/// size, no allocation. `out` is overwritten; its status is also returned.
class ChainSolver {
 public:
  ChainSolver();
  ~ChainSolver();
  ChainSolver(ChainSolver&&) noexcept;
  ChainSolver& operator=(ChainSolver&&) noexcept;

  SolveStatus solve(const FlatConstants& k, std::span<const Keyframe> keyframes, std::span<const double> durations_s,
                    ChainSolution& out);

  /// After a successful solve: dF/d(duration_i) of a function of the optimal chain, the chain
  /// re-optimizing its free jets as the durations move (implicit differentiation of the optimality
  /// conditions: one adjoint solve per axis with the factorization already made). `out` has one
  /// entry per segment. This is what lets the timing optimizer treat the lean and speed limits as
  /// penalties with exact gradients.
  void total_duration_derivative(const ChainFunctionGradient& partial, std::span<double> out);

  /// After a successful solve: the same derivative for many functions of single segments at once,
  /// row k of `out` (row-major, rows.size() x segments) dF_k/d(duration_j). One linear solve per
  /// duration (how every jet moves with it) serves all rows, instead of one adjoint solve per row:
  /// the Jacobian of many sampled limits costs about a chain solve per duration. With `band` > 0,
  /// each duration's response is followed over the `band` segments either side of its own only (it
  /// falls geometrically along the chain, about by half a segment on the planners' chains) and the
  /// entries further out are zero: an approximation, cheaper on long chains.
  void segment_functions_jacobian(std::span<const SegmentFunctionGradient> rows, std::span<double> out,
                                  std::size_t band = 0);

 private:
  struct Workspace;
  std::unique_ptr<Workspace> workspace_;
};

/// The same with durations taken from the keyframe times (which must increase strictly).
[[nodiscard]] ChainSolution solve_chain(const FlatConstants& k, std::span<const Keyframe> keyframes);

/// d(cost)/d(duration_i) of an optimal chain, analytically: the keyframe
/// conditions do not depend on the durations, so by the envelope theorem the
/// derivative is that of each segment's crackle at its fixed end jets.
[[nodiscard]] std::vector<double> crackle_gradient(const Chain& chain);
/// The same into `out` (one entry per segment), without allocating.
void crackle_gradient(const Chain& chain, std::span<double> out);

/// Largest combined lean (rad) and speed (m/s) over the whole chain.
[[nodiscard]] double max_combined_lean_rad(const Chain& chain, double gravity_mps2);
[[nodiscard]] double max_speed_mps(const Chain& chain, const FlatConstants& k);

/// True when a keyframe fixes a combined lean or speed above its limit: no timing can meet it.
[[nodiscard]] bool keyframes_exceed_limits(std::span<const Keyframe> keyframes, const ChainLimits& limits);

struct ChainStretch {
  SolveStatus status = SolveStatus::kInvalidInput;
  Chain chain;                  ///< Valid only when status == kOk.
  double cost = 0.0;            ///< Its crackle, summed over both axes and all segments.
  double stretch_factor = 1.0;  ///< All durations were multiplied by this (>= 1).
  double max_lean_rad = 0.0;
  double max_speed_mps = 0.0;
};

/// Scales all durations by the smallest common factor >= 1 (within 1%) for
/// which the re-solved chain keeps its combined lean (and speed) within the
/// limits: the two-keyframe stretch, generalized. kLeanLimitUnreachable when a
/// keyframe fixes a lean or speed above its limit or no factor up to 1e4 works.
[[nodiscard]] ChainStretch stretch_chain(const FlatConstants& k, std::span<const Keyframe> keyframes,
                                         std::span<const double> durations_s, const ChainLimits& limits);

}  // namespace flatnav
