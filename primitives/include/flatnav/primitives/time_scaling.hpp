#pragma once
// The lean limit as a safety knob: find the shortest duration whose combined
// lean sqrt(lean_x^2 + lean_y^2) stays within a limit.

#include "flatnav/primitives/planar_extrema.hpp"
#include "flatnav/primitives/segment_qp.hpp"

namespace flatnav {

/// True when both axes fix position at both ends and velocity, lean, lean rate
/// and lean acceleration to zero there: then time scaling is exact.
[[nodiscard]] bool is_rest_to_rest(const PlanarProblem& problem);

struct StretchResult {
  SolveStatus status = SolveStatus::kInvalidInput;
  PlanarSegment segment;        ///< Valid only when status == kOk.
  double stretch_factor = 1.0;  ///< duration / requested duration, >= 1.
  double max_lean_rad = 0.0;    ///< Combined lean maximum of `segment`.
};

/// Solves the problem at duration_s and, when its combined lean exceeds
/// lean_limit_rad, lengthens the duration to the shortest one (within 1%) that
/// meets the limit. Rest-to-rest problems use the exact closed form
/// T * sqrt(max_lean / limit); others are re-solved with their physical boundary
/// values for each candidate duration. kLeanLimitUnreachable when a fixed lean
/// already exceeds the limit or no duration up to 1e4 times the request meets it.
[[nodiscard]] StretchResult stretch_to_lean_limit(const FlatConstants& k, const PlanarProblem& problem,
                                                  double duration_s, double lean_limit_rad);

/// stretch_to_lean_limit, then, when the segment's speed passes speed_limit_mps, the shortest longer
/// duration (within 0.5%) that keeps both limits: one segment, no chain. A rest-to-rest segment is
/// retimed exactly (no re-solve); others are re-solved per candidate. max_lean_rad is the result's.
/// kInvalidInput on a speed limit that is not positive (infinity: no speed limit).
[[nodiscard]] StretchResult stretch_to_limits(const FlatConstants& k, const PlanarProblem& problem, double duration_s,
                                              double lean_limit_rad, double speed_limit_mps);

/// The same, always through the general re-solving search (the closed form is
/// skipped); exposed so the two can be compared.
[[nodiscard]] StretchResult stretch_by_search(const FlatConstants& k, const PlanarProblem& problem, double duration_s,
                                              double lean_limit_rad);

}  // namespace flatnav
