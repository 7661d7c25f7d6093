#pragma once
// Stopping trajectories: from a measured state to rest, generated within
// one control step. The initial state is fixed (position, velocity, lean, lean
// rate, lean acceleration), the end is at rest with the position free, and the
// duration is the shortest that keeps the combined lean within the normal
// limit, or within the emergency limit when the normal one cannot be met.

#include <optional>

#include "flatnav/primitives/time_scaling.hpp"

namespace flatnav {

struct StoppingTrajectory {
  SolveStatus status = SolveStatus::kInvalidInput;
  PlanarSegment segment;        ///< Starts at t = 0 at the measured state.
  double lean_limit_rad = 0.0;  ///< The limit it was stretched to.
  bool emergency = false;       ///< True when the normal limit could not be met.
};

/// `duration_s`: fixed duration; when absent, the shortest from `shortest_guess_s` up that meets a limit.
[[nodiscard]] StoppingTrajectory stopping_trajectory(const FlatConstants& k, const PlanarState& state,
                                                     double lean_limit_rad, double emergency_lean_limit_rad,
                                                     std::optional<double> duration_s = std::nullopt,
                                                     double shortest_guess_s = 0.5);

}  // namespace flatnav
