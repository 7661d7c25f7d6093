#pragma once
// The chain timing optimizer behind auto_time_chain: over log-durations x,
//
//   minimize  sum_i T_i + w * crackle(T)   such that every sampled lean and speed is within its limit,
//
// by sequential quadratic programming. Each iteration linearizes the samples near their segments'
// peaks (ChainSolver::segment_functions_jacobian: how every sample moves with every duration, the
// chain re-optimizing its free jets), takes the step of a QP with a diagonal Hessian (the time's own
// curvature plus the limits' through their multipliers), and keeps it once the l1 merit falls. The
// samples' linearization is what the earlier penalty method lacked: it crawled along the limits.

#include <vector>

#include "flatnav/primitives/deadline.hpp"
#include "timing_samples.hpp"

namespace flatnav::timing {

struct SqpOptions {
  /// Stops once a step changes the durations by less than this share, or once the samples are
  /// within a per cent of their target and a step changes the total duration by less than it.
  double relative_tolerance = 1e-4;
  int max_evaluations = 400;  ///< Chain solves allowed.
  Deadline deadline;          ///< Checked before every chain solve.
};

struct SqpResult {
  bool solved = false;  ///< x's chain solved (it is `solution`); false: x is unchanged.
  bool deadline_passed = false;
  int evaluations = 0;  ///< Chain solves.
};

/// Minimizes from x (log-durations within the bounds, their chain solving), leaving in x the best
/// point the merit accepted and in `solution` its chain.
SqpResult minimize_sqp(const Problem& problem, const SqpOptions& options, ChainSolver& solver, std::vector<double>& x,
                       ChainSolution& solution);

}  // namespace flatnav::timing
