#include "flatnav/primitives/planar_frames.hpp"

#include <algorithm>
#include <cmath>

namespace flatnav {

PlanarState in_parent_frame(const PlanarState& in_child, const PlanarPose& child_in_parent) {
  const double c = std::cos(child_in_parent.yaw_rad), s = std::sin(child_in_parent.yaw_rad);
  PlanarState out;
  const auto turn = [&](double AxisState::*field) {
    out.x.*field = c * (in_child.x.*field) - s * (in_child.y.*field);
    out.y.*field = s * (in_child.x.*field) + c * (in_child.y.*field);
  };
  for (double AxisState::*field : {&AxisState::x_m, &AxisState::v_mps, &AxisState::lean_rad,
                                   &AxisState::lean_rate_radps, &AxisState::lean_accel_radps2})
    turn(field);
  out.x.x_m += child_in_parent.x_m, out.y.x_m += child_in_parent.y_m;
  return out;
}

double yaw_of_quaternion(double w, double x, double y, double z) {
  return std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

std::array<double, 4> lean_quaternion_xyzw(double lean_x_rad, double lean_y_rad) {
  // q = q_y(lean_x) q_x(-lean_y)
  const double cp = std::cos(0.5 * lean_x_rad), sp = std::sin(0.5 * lean_x_rad);
  const double cr = std::cos(-0.5 * lean_y_rad), sr = std::sin(-0.5 * lean_y_rad);
  return {cp * sr, sp * cr, -sp * sr, cp * cr};
}

PlanarLean lean_of_quaternion(double w, double x, double y, double z) {
  const double up_x = 2.0 * (x * z + w * y), up_y = 2.0 * (y * z - w * x), up_z = 1.0 - 2.0 * (x * x + y * y);
  return {std::atan2(up_x, up_z), std::asin(std::clamp(up_y, -1.0, 1.0))};
}

}  // namespace flatnav
