#pragma once
// The one disturbance detector: when the measured state has left the
// reference far enough that the supervisor must act (simulate --recover stops;
// the navigator rejoins the plan or stops). Both use it with their own
// thresholds.

#include <array>

#include "flatnav/primitives/flat_map.hpp"
#include "flatnav/sim/controllers.hpp"

namespace flatnav {

/// Tracking errors that count as a disturbance. A velocity error counts only together with a position
/// error above `drift_m` (when it is > 0): a controller without the torque feed-forward lags a fast
/// lean-limited segment by a few tenths of a m/s, and that alone is not a push. (The navigator asks
/// for no drift: with the feed-forward its controllers follow a plan within millimetres, and a push
/// noticed a few control steps late may already have no clear stop left.)
struct DisturbanceThresholds {
  double position_error_m = 0.15;
  double velocity_error_mps = 0.25;
  double drift_m = 0.0;
  double lean_error_rad = 0.0524;  ///< 3 degrees
};

/// True when the measured state is off the reference by any threshold.
[[nodiscard]] bool disturbed(const PlanarState& reference, const PlanarState& measured,
                             const DisturbanceThresholds& thresholds);

}  // namespace flatnav
