#pragma once
// One status enum for every math routine in primitives: a caller switches on
// it and never parses a message to learn what happened.

#include <string>
#include <string_view>
#include <utility>

namespace flatnav {

enum class SolveStatus {
  kOk,                    ///< A solution was found and meets every fixed condition.
  kInvalidInput,          ///< A NaN or infinite number, a non-positive duration, or a condition outside [0, 1].
  kTooManyConditions,     ///< More conditions than the fixed-size solver holds (kMaxConditions).
  kUnderdetermined,       ///< Fewer than 5 independent conditions pin the degree <= 4 part: no unique minimizer.
  kInconsistent,          ///< The fixed conditions contradict each other: no segment meets them all.
  kLeanLimitUnreachable,  ///< No duration keeps the combined lean within the limit (e.g. a fixed lean above it).
  kIllConditioned,        ///< The solution misses its own fixed conditions: the duration is too short or too
                          ///< long for double precision (every solve is checked before it is returned).
  kDeadlinePassed,        ///< The caller's Deadline passed before a result was complete: nothing is returned.
};

/// The verdict on a parameter set (a robot, a lattice): kOk, or kInvalidInput and the first problem
/// found, naming the field and what is wrong with it.
struct Validation {
  SolveStatus status = SolveStatus::kOk;
  std::string problem;  ///< Empty when kOk.

  [[nodiscard]] bool valid() const { return status == SolveStatus::kOk; }
  /// kOk for no problem (an empty string), else kInvalidInput with it.
  [[nodiscard]] static Validation from_problem(std::string problem) {
    if (problem.empty()) return {};
    return {SolveStatus::kInvalidInput, std::move(problem)};
  }
};

/// A short human-readable phrase for a status, for one-line error messages.
constexpr std::string_view to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::kOk: return "ok";
    case SolveStatus::kInvalidInput:
      return "invalid input (NaN, infinite, non-positive duration or time outside the segment)";
    case SolveStatus::kTooManyConditions: return "too many conditions for one segment";
    case SolveStatus::kUnderdetermined:
      return "underdetermined: fewer than 5 independent conditions fix the trajectory";
    case SolveStatus::kInconsistent: return "inconsistent: the fixed conditions contradict each other";
    case SolveStatus::kLeanLimitUnreachable: return "the lean limit cannot be met by any duration";
    case SolveStatus::kIllConditioned:
      return "ill-conditioned: at this duration the solution would miss its own conditions (too short or too long)";
    case SolveStatus::kDeadlinePassed: return "the deadline passed before the result was complete";
  }
  return "unknown status";
}

}  // namespace flatnav
