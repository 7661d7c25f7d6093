#include "flatnav/sim/dynamics.hpp"

#include "flatnav/sim/detail/lean_series.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

namespace flatnav {
namespace {

/// Both axes side by side: each quantity a pair (x, y), so that every operation of the model,
/// division and square root included, runs on both axes at once (two-lane SIMD).
using Pair = detail::LeanPair;
using detail::lean_sin_cos;

struct AxisPair {
  Pair theta, phi, theta_rate, phi_rate;
};

/// The model, once: (theta'', phi'') of both axes from the mass matrix, the Coriolis and gravity
/// terms and the ball-body friction, under the (saturated) torques.
///
/// The motor rate of each RK4 stage comes from the previous stage's acceleration, so the friction
/// (square root, then division) is the chain every stage waits on. It is written to end as soon as
/// it can: one division a stage, by det sqrt(w^2 + eps^2), with both numerators formed beside it
/// (bench_sim times the step).
[[gnu::always_inline]] inline void pair_accelerations(const Plant& plant, const AxisPair& p, const Pair& tau,
                                                      Pair& theta_acc, Pair& phi_acc) {
  const FlatConstants& k = plant.constants;
  const PlantOptions& o = plant.options;
  Pair sn = p.phi, c = Pair::Ones(), centripetal = Pair::Zero();
  if (!o.linearized) {
    lean_sin_cos(p.phi, sn, c);
    centripetal = k.beta * sn * p.phi_rate * p.phi_rate;
  }
  const Pair m12 = k.alpha + k.beta * c, m22 = (k.alpha + k.gamma) + (2.0 * k.beta) * c;
  const Pair f2 = centripetal + (k.beta * k.gravity_mps2 / k.radius_m) * sn;
  const Pair det = k.alpha * m22 - m12 * m12;
  Pair f1 = tau + centripetal;  // without the Coulomb term
  if (!o.friction) {
    const Pair inverse_det = 1.0 / det;
    theta_acc = (m22 * f1 - m12 * f2) * inverse_det;
    phi_acc = (k.alpha * f2 - m12 * f1) * inverse_det;
    return;
  }
  f1 -= plant.viscous_friction_nms * p.theta_rate;
  const double eps2 = o.coulomb_smoothing_radps * o.coulomb_smoothing_radps;
  const Pair coulomb = plant.coulomb_friction_nm * p.theta_rate;  // over sqrt(w^2 + eps^2): smooth_sign
  const Pair root = (p.theta_rate.square() + eps2).sqrt();
  const Pair inverse = 1.0 / (det * root);  // the one division, after the square root and det
  theta_acc = ((m22 * f1 - m12 * f2) * root - m22 * coulomb) * inverse;
  phi_acc = ((k.alpha * f2 - m12 * f1) * root + m12 * coulomb) * inverse;
}

/// The state's time derivative.
[[gnu::always_inline]] inline AxisPair pair_derivative(const Plant& plant, const AxisPair& p, const Pair& tau) {
  AxisPair d{p.theta_rate, p.phi_rate, Pair(), Pair()};
  pair_accelerations(plant, p, tau, d.theta_rate, d.phi_rate);
  return d;
}

/// p + h d.
[[gnu::always_inline]] inline AxisPair add(const AxisPair& p, const AxisPair& d, double h) {
  return AxisPair{p.theta + h * d.theta, p.phi + h * d.phi, p.theta_rate + h * d.theta_rate,
                  p.phi_rate + h * d.phi_rate};
}

}  // namespace

Plant::Plant(const Robot& robot, const PlantOptions& plant_options)
    : constants(robot.flat()),
      viscous_friction_nms(robot.model().viscous_friction_nms),
      coulomb_friction_nm(robot.model().coulomb_friction_nm),
      max_torque_nm(robot.model().max_torque_nm),
      options(plant_options) {}

std::array<double, 2> Plant::accelerations(const PlantAxis& s, double tau_nm) const {
  const AxisPair p{Pair::Constant(s.theta_rad), Pair::Constant(s.phi_rad), Pair::Constant(s.theta_rate_radps),
                   Pair::Constant(s.phi_rate_radps)};
  Pair theta_acc, phi_acc;
  pair_accelerations(*this, p, Pair::Constant(tau_nm), theta_acc, phi_acc);
  return {theta_acc(0), phi_acc(0)};
}

void Plant::step(PlantState& state, const std::array<double, 2>& torques_nm, double dt) const {
  advance(state, torques_nm, dt, 1);
}

void Plant::advance(PlantState& state, const std::array<double, 2>& torques_nm, double dt, int steps) const {
  const Pair tau(std::clamp(torques_nm[0], -max_torque_nm, max_torque_nm),
                 std::clamp(torques_nm[1], -max_torque_nm, max_torque_nm));
  // The state stays in pairs from the first step to the last.
  AxisPair s{Pair(state[0].theta_rad, state[1].theta_rad), Pair(state[0].phi_rad, state[1].phi_rad),
             Pair(state[0].theta_rate_radps, state[1].theta_rate_radps),
             Pair(state[0].phi_rate_radps, state[1].phi_rate_radps)};
  for (int i = 0; i < steps; ++i) {
    const AxisPair k1 = pair_derivative(*this, s, tau);
    const AxisPair k2 = pair_derivative(*this, add(s, k1, dt / 2), tau);
    const AxisPair k3 = pair_derivative(*this, add(s, k2, dt / 2), tau);
    const AxisPair k4 = pair_derivative(*this, add(s, k3, dt), tau);
    s.theta += dt / 6 * (k1.theta + 2 * k2.theta + 2 * k3.theta + k4.theta);
    s.phi += dt / 6 * (k1.phi + 2 * k2.phi + 2 * k3.phi + k4.phi);
    s.theta_rate += dt / 6 * (k1.theta_rate + 2 * k2.theta_rate + 2 * k3.theta_rate + k4.theta_rate);
    s.phi_rate += dt / 6 * (k1.phi_rate + 2 * k2.phi_rate + 2 * k3.phi_rate + k4.phi_rate);
  }
  for (int axis = 0; axis < 2; ++axis) {
    state[axis] = {s.theta(axis), s.phi(axis), s.theta_rate(axis), s.phi_rate(axis)};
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
