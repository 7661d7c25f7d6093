#include "flatnav/control/disturbance.hpp"

#include <algorithm>
#include <cmath>

namespace flatnav {

bool disturbed(const PlanarState& ref, const PlanarState& m, const DisturbanceThresholds& o) {
  const double position = std::hypot(ref.x.x_m - m.x.x_m, ref.y.x_m - m.y.x_m);
  const double velocity = std::hypot(ref.x.v_mps - m.x.v_mps, ref.y.v_mps - m.y.v_mps);
  const double lean = std::hypot(ref.x.lean_rad - m.x.lean_rad, ref.y.lean_rad - m.y.lean_rad);
  return position > o.position_error_m ||
         (velocity > o.velocity_error_mps && (o.drift_m <= 0.0 || position > o.drift_m)) || lean > o.lean_error_rad;
}

double DisturbanceDetector::velocity_threshold_mps() const {
  const double floor_mps = thresholds_.velocity_noise_sigmas * std::sqrt(velocity_mean_square_);
  return std::max(thresholds_.velocity_error_mps, std::min(floor_mps, thresholds_.velocity_noise_cap_mps));
}

bool DisturbanceDetector::disturbed(const PlanarState& ref, const PlanarState& m, double t_s) {
  const double dt_s = last_t_s_ ? std::clamp(t_s - *last_t_s_, 0.0, kMaxGap_s) : 0.0;
  last_t_s_ = t_s;
  DisturbanceThresholds now = thresholds_;
  now.velocity_error_mps = velocity_threshold_mps();
  if (flatnav::disturbed(ref, m, now)) return true;
  const double error_mps = std::hypot(ref.x.v_mps - m.x.v_mps, ref.y.v_mps - m.y.v_mps);
  if (thresholds_.velocity_noise_sigmas > 0.0 && dt_s > 0.0) {
    const double weight = std::min(1.0, dt_s / thresholds_.noise_time_s);
    velocity_mean_square_ += weight * (error_mps * error_mps - velocity_mean_square_);
  }
  return false;
}

}  // namespace flatnav
