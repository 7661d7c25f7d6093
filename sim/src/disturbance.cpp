#include "flatnav/sim/disturbance.hpp"

#include <cmath>

namespace flatnav {

bool disturbed(const PlanarState& ref, const PlanarState& m, const DisturbanceThresholds& o) {
  const double position = std::hypot(ref.x.x_m - m.x.x_m, ref.y.x_m - m.y.x_m);
  const double velocity = std::hypot(ref.x.v_mps - m.x.v_mps, ref.y.v_mps - m.y.v_mps);
  const double lean = std::hypot(ref.x.lean_rad - m.x.lean_rad, ref.y.lean_rad - m.y.lean_rad);
  return position > o.position_error_m || (velocity > o.velocity_error_mps && (o.drift_m <= 0.0 || position > o.drift_m)) ||
         lean > o.lean_error_rad;
}

}  // namespace flatnav
