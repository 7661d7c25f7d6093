#pragma once
// The one disturbance detector: when the measured state has left the
// reference far enough that the supervisor must act (simulate --recover stops;
// the navigator rejoins the plan or stops). Both use it with their own
// thresholds.

#include <array>
#include <optional>

#include "flatnav/primitives/flat_map.hpp"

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
  /// When > 0, the velocity threshold rises to this many times the velocity error's running RMS
  /// (DisturbanceDetector only), so that a noisy sensor's jitter is not taken for pushes ...
  double velocity_noise_sigmas = 0.0;
  double velocity_noise_cap_mps = 1.0;  ///< ... but never above this.
  double noise_time_s = 1.0;            ///< Time constant of that running RMS.
};

/// True when the measured state is off the reference by any threshold.
[[nodiscard]] bool disturbed(const PlanarState& reference, const PlanarState& measured,
                             const DisturbanceThresholds& thresholds);

/// `disturbed` with a noise floor: the velocity error's running mean square, so that the velocity
/// threshold is velocity_noise_sigmas RMS when that is above the fixed one, up to the cap, and a noisy
/// sensor's jitter is not taken for pushes. Every undisturbed step feeds the floor, so an error that
/// builds up slowly (over tenths of a second) raises its own velocity threshold as it grows: such an
/// error is caught by the position threshold instead. With an exact sensor the floor stays near zero
/// and the fixed threshold holds.
class DisturbanceDetector {
 public:
  explicit DisturbanceDetector(const DisturbanceThresholds& thresholds) : thresholds_(thresholds) {}
  /// The check for the control step at t_s. The floor is weighed by time, so measurements at any
  /// rate do; a gap counts as at most kMaxGap_s.
  [[nodiscard]] bool disturbed(const PlanarState& reference, const PlanarState& measured, double t_s);
  [[nodiscard]] double velocity_threshold_mps() const;
  /// Carries on the noise floor another detector measured (the same sensor under a new plan or goal).
  void keep_noise_floor_of(const DisturbanceDetector& other) { velocity_mean_square_ = other.velocity_mean_square_; }

  static constexpr double kMaxGap_s = 0.1;

 private:
  DisturbanceThresholds thresholds_;
  double velocity_mean_square_ = 0.0;
  std::optional<double> last_t_s_;
};

}  // namespace flatnav
