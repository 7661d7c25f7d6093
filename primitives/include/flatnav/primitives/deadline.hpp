#pragma once
// A deadline on the steady clock, the one way every long computation in flatnav is told when to
// stop (as OMPL's PlannerTerminationCondition): loops that can run long check it at each step and
// return what they have, or say that the deadline passed, instead of running on.

#include <algorithm>
#include <chrono>
#include <cmath>

namespace flatnav {

/// A point on the steady clock, or none (never passes). A small value type: copy it freely.
class Deadline {
 public:
  using Clock = std::chrono::steady_clock;

  /// No deadline.
  constexpr Deadline() = default;
  explicit constexpr Deadline(Clock::time_point at) : at_(at) {}

  /// budget_ms after `from`: infinity gives none; zero, a negative or a NaN budget one already passed.
  [[nodiscard]] static Deadline after_ms(double budget_ms, Clock::time_point from = Clock::now()) {
    if (std::isinf(budget_ms) && budget_ms > 0.0) return {};
    if (!(budget_ms > 0.0)) return Deadline(from);
    constexpr double kMaxMs = 1e12;  // about 30 years: beyond it the clock's count could overflow
    return Deadline(from + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double, std::milli>(std::min(budget_ms, kMaxMs))));
  }

  /// True once the clock has reached the deadline (reads the clock: about 20 ns).
  [[nodiscard]] bool passed() const { return bounded() && Clock::now() >= at_; }
  [[nodiscard]] constexpr bool bounded() const { return at_ != Clock::time_point::max(); }
  /// Milliseconds left (negative once passed; infinity without a deadline).
  [[nodiscard]] double remaining_ms() const {
    if (!bounded()) return HUGE_VAL;
    return std::chrono::duration<double, std::milli>(at_ - Clock::now()).count();
  }

 private:
  Clock::time_point at_ = Clock::time_point::max();
};

}  // namespace flatnav
