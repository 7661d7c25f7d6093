#pragma once
// The chain timing optimizer before timing_sqp, kept for the closed loop: over log-durations x,
//
//   minimize  sum_i T_i + w * crackle(T) + mu * P(T)   (L-BFGS, NLopt),
//
// where P penalizes the combined lean and the speed past their target at the samples of every
// segment, (ratio^2 - 1)^2, with an exact gradient (one adjoint solve per axis,
// ChainSolver::total_duration_derivative). It stops short of the limits: the slack it leaves is
// what the closed loop's recovery from pushes has been tuned on (TimingMethod::kPenalty).

#include <memory>
#include <vector>

#include "flatnav/primitives/deadline.hpp"
#include "timing_samples.hpp"

namespace flatnav::timing {

/// One optimizer for one problem, run in rounds of a growing penalty weight.
class PenaltyTiming {
 public:
  /// `relative_tolerance`: it stops once a step changes the durations by less than this share.
  PenaltyTiming(const Problem& problem, double relative_tolerance, Deadline deadline, ChainSolver& solver);
  ~PenaltyTiming();
  PenaltyTiming(const PenaltyTiming&) = delete;
  PenaltyTiming& operator=(const PenaltyTiming&) = delete;

  /// Minimizes with penalty weight mu from x, within `max_evaluations` chain solves; x becomes the
  /// result unless the optimizer failed (then it is kept).
  void round(double mu, int max_evaluations, std::vector<double>& x);

  [[nodiscard]] int evaluations() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace flatnav::timing
