#pragma once
// The minimum-crackle segment: minimize integral (S^(5))^2 dt over a nonic
// subject to linear equality conditions on the flat-output jet at instants of
// the segment. Absent conditions are free. Conditions that fix whole end-jet
// components take one precomputed operator per pattern of them (1,024 in all,
// constant data the build generates: no solve builds a table, the first one in a
// process included); others go through the KKT system [2H A'; A 0][c; mu] =
// [0; b] with fixed-capacity Eigen types. No heap allocation anywhere in
// solve_segment.

#include <array>

#include "flatnav/primitives/flat_map.hpp"
#include "flatnav/primitives/segment.hpp"
#include "flatnav/primitives/status.hpp"

namespace flatnav {

/// Capacity of one axis problem: two keyframes with every named quantity, plus general ones.
inline constexpr int kMaxConditions = 20;

/// One linear equality on the jet at unit time s in [0, 1] (0 = start, 1 = end).
/// For a named quantity the weights follow from the robot; Quantity-free (general)
/// conditions carry their own weights: sum_j weights[j] * S^(j)(s * T) = value.
struct Condition {
  double s = 0.0;
  bool general = false;  ///< true: use `weights`; false: use `quantity`.
  Quantity quantity = Quantity::kPosition;
  FlatJet weights{};
  double value = 0.0;
};

[[nodiscard]] constexpr Condition at_start(Quantity q, double value) { return {0.0, false, q, {}, value}; }
[[nodiscard]] constexpr Condition at_end(Quantity q, double value) { return {1.0, false, q, {}, value}; }
[[nodiscard]] constexpr Condition general_condition(double s, const FlatJet& weights, double value) {
  return {s, true, Quantity::kPosition, weights, value};
}

/// The fixed conditions of one axis: a fixed-capacity list (no heap).
class AxisProblem {
 public:
  /// Adds a condition; false (and nothing added) when the problem is full.
  bool add(const Condition& condition);
  [[nodiscard]] int size() const { return count_; }
  [[nodiscard]] const Condition& operator[](int i) const { return conditions_[i]; }
  [[nodiscard]] const Condition* begin() const { return conditions_.data(); }
  [[nodiscard]] const Condition* end() const { return conditions_.data() + count_; }
  /// True when a condition fixes `quantity` at unit time s (to within 1e-12).
  [[nodiscard]] bool fixes(Quantity quantity, double s) const;
  /// The value fixed for `quantity` at s; precondition: fixes(quantity, s).
  [[nodiscard]] double value_of(Quantity quantity, double s) const;

 private:
  std::array<Condition, kMaxConditions> conditions_{};
  int count_ = 0;
};

/// Two axes with shared timing.
struct PlanarProblem {
  AxisProblem x;
  AxisProblem y;
};

struct SegmentSolution {
  SolveStatus status = SolveStatus::kInvalidInput;
  Segment segment;    ///< Valid only when status == kOk.
  double cost = 0.0;  ///< Crackle integral of the solution.
};

struct PlanarSolution {
  SolveStatus status = SolveStatus::kInvalidInput;
  PlanarSegment segment;  ///< Valid only when status == kOk.
};

/// The minimum-crackle nonic of duration_s meeting every condition.
/// kUnderdetermined when the conditions leave a polynomial of degree <= 4 free
/// (the cost cannot pick one); kInconsistent when no nonic meets them all.
[[nodiscard]] SegmentSolution solve_segment(const FlatConstants& k, const AxisProblem& problem, double duration_s);

/// Both axes with the same duration; the first failing axis' status otherwise.
[[nodiscard]] PlanarSolution solve_planar(const FlatConstants& k, const PlanarProblem& problem, double duration_s);

/// The cost Hessian on unit time: J = T^-9 c' H c.
[[nodiscard]] std::array<std::array<double, kNumCoefficients>, kNumCoefficients> crackle_hessian();

}  // namespace flatnav
