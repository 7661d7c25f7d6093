#include "flatnav/sim/dynamics.hpp"

#include <algorithm>
#include <cmath>

namespace flatnav {

Plant::Plant(const RobotModel& robot, const PlantOptions& plant_options)
    : constants(flat_constants(robot)),
      viscous_friction_nms(robot.viscous_friction_nms),
      coulomb_friction_nm(robot.coulomb_friction_nm),
      max_torque_nm(robot.max_torque_nm),
      options(plant_options) {}

std::array<double, 2> Plant::accelerations(const PlantAxis& s, double tau_nm) const {
  const FlatConstants& k = constants;
  const double c = options.linearized ? 1.0 : std::cos(s.phi_rad);
  const double sn = options.linearized ? s.phi_rad : std::sin(s.phi_rad);
  const double centripetal = options.linearized ? 0.0 : k.beta * sn * s.phi_rate_radps * s.phi_rate_radps;
  double friction = 0.0;
  if (options.friction) {
    friction = viscous_friction_nms * s.theta_rate_radps +
               coulomb_friction_nm * smooth_sign(s.theta_rate_radps, options.coulomb_smoothing_radps);
  }
  const double m11 = k.alpha, m12 = k.alpha + k.beta * c, m22 = k.alpha + k.gamma + 2.0 * k.beta * c;
  const double f1 = tau_nm - friction + centripetal;
  const double f2 = centripetal + k.beta * k.gravity_mps2 / k.radius_m * sn;
  const double det = m11 * m22 - m12 * m12;
  return {(m22 * f1 - m12 * f2) / det, (m11 * f2 - m12 * f1) / det};
}

void Plant::step(PlantState& state, const std::array<double, 2>& torques_nm, double dt) const {
  for (int axis = 0; axis < 2; ++axis) {
    const double tau = std::clamp(torques_nm[axis], -max_torque_nm, max_torque_nm);
    PlantAxis& s = state[axis];
    auto derivative = [&](const PlantAxis& p) {
      const auto acc = accelerations(p, tau);
      return PlantAxis{p.theta_rate_radps, p.phi_rate_radps, acc[0], acc[1]};
    };
    auto add = [](const PlantAxis& p, const PlantAxis& d, double h) {
      return PlantAxis{p.theta_rad + h * d.theta_rad, p.phi_rad + h * d.phi_rad,
                       p.theta_rate_radps + h * d.theta_rate_radps, p.phi_rate_radps + h * d.phi_rate_radps};
    };
    const PlantAxis k1 = derivative(s);
    const PlantAxis k2 = derivative(add(s, k1, dt / 2));
    const PlantAxis k3 = derivative(add(s, k2, dt / 2));
    const PlantAxis k4 = derivative(add(s, k3, dt));
    s.theta_rad += dt / 6 * (k1.theta_rad + 2 * k2.theta_rad + 2 * k3.theta_rad + k4.theta_rad);
    s.phi_rad += dt / 6 * (k1.phi_rad + 2 * k2.phi_rad + 2 * k3.phi_rad + k4.phi_rad);
    s.theta_rate_radps +=
        dt / 6 * (k1.theta_rate_radps + 2 * k2.theta_rate_radps + 2 * k3.theta_rate_radps + k4.theta_rate_radps);
    s.phi_rate_radps +=
        dt / 6 * (k1.phi_rate_radps + 2 * k2.phi_rate_radps + 2 * k3.phi_rate_radps + k4.phi_rate_radps);
  }
}

double Plant::energy_j(const PlantAxis& s) const {
  const FlatConstants& k = constants;
  const double psi_rate = s.theta_rate_radps + s.phi_rate_radps;  // absolute ball rotation
  const double kinetic = 0.5 * k.alpha * psi_rate * psi_rate +
                         k.beta * std::cos(s.phi_rad) * psi_rate * s.phi_rate_radps +
                         0.5 * k.gamma * s.phi_rate_radps * s.phi_rate_radps;
  return kinetic + k.beta * k.gravity_mps2 / k.radius_m * std::cos(s.phi_rad);  // m_body g l cos phi
}

AxisState observed_state(const FlatConstants& k, const PlantAxis& s) {
  return {k.radius_m * (s.theta_rad + s.phi_rad), k.radius_m * (s.theta_rate_radps + s.phi_rate_radps), s.phi_rad,
          s.phi_rate_radps, 0.0};
}

PlantAxis plant_from_state(const FlatConstants& k, const AxisState& s) {
  return {s.x_m / k.radius_m - s.lean_rad, s.lean_rad, s.v_mps / k.radius_m - s.lean_rate_radps, s.lean_rate_radps};
}

}  // namespace flatnav
