#include "flatnav/sim/disturbance.hpp"

#include <cmath>

namespace flatnav {

bool disturbed(const std::array<AxisState, 2>& ref, const Measured& m, const DisturbanceThresholds& o) {
  const double position = std::hypot(ref[0].x_m - m.x.x_m, ref[1].x_m - m.y.x_m);
  const double velocity = std::hypot(ref[0].v_mps - m.x.v_mps, ref[1].v_mps - m.y.v_mps);
  const double lean = std::hypot(ref[0].lean_rad - m.x.lean_rad, ref[1].lean_rad - m.y.lean_rad);
  return position > o.position_error_m || (velocity > o.velocity_error_mps && (o.drift_m <= 0.0 || position > o.drift_m)) ||
         lean > o.lean_error_rad;
}

}  // namespace flatnav
