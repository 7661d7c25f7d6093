#include "flatnav/sim/controllers.hpp"

#include "flatnav/sim/detail/lean_series.hpp"
#include "flatnav/sim/dynamics.hpp"
#include "flatnav/sim/lqr.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace flatnav {

ControllerGains controller_gains(const Robot& robot) {
  const FlatConstants& k = robot.flat();
  const RobotModel& model = robot.model();
  const double det = k.alpha * k.gamma - k.beta * k.beta;
  const double a = k.alpha * k.beta * k.gravity_mps2 / (k.radius_m * det);
  const double b = -(k.alpha + k.beta) / det;
  const double p = model.balancer_bandwidth_radps;
  ControllerGains g;
  // s^3 + b Kd s^2 + (b Kp - a) s + b Ki = (s + p)^3 for tau = Kp e + Ki int(e) + Kd e', e = lean_cmd - lean.
  g.lean_d = 3.0 * p / b;
  g.lean_p = (3.0 * p * p + a) / b;
  g.lean_i = p * p * p / b;
  const double c = k.radius_m * k.gravity_mps2 / k.lambda1;
  const double w = model.position_bandwidth_radps;
  g.position_p = w * w / c;
  g.velocity_p = 2.0 * model.position_damping_ratio * w / c;
  const double q = model.inverse_dynamics_bandwidth_radps;
  g.flat = {q * q * q * q, 4 * q * q * q, 6 * q * q, 4 * q};  // (s + q)^4
  return g;
}

Controller::Controller(ControllerKind kind, const Robot& robot)
    : kind_(kind),
      constants_(robot.flat()),
      gains_(controller_gains(robot)),
      viscous_friction_nms_(robot.model().viscous_friction_nms),
      coulomb_friction_nm_(robot.model().coulomb_friction_nm),
      torque_feedforward_(robot.model().torque_feedforward),
      max_torque_nm_(robot.model().max_torque_nm) {
  if (kind_ == ControllerKind::kLqr) {
    const DareSolution design = lqr_design(robot);
    if (design.status != DareStatus::kConverged)
      throw std::invalid_argument("the LQR design (lqr_* weights) has no stabilizing solution");
    lqr_gain_ = design.k;
  }
}

void Controller::reset() { lean_integral_ = {0.0, 0.0}; }

double Controller::model_torque(double phi, double phi_rate, double phi_accel, double v_mps) const {
  // The linearized internal dynamics fix theta'' once phi'' is chosen.
  const double g = constants_.gravity_mps2;
  const double theta_accel = (g * phi - constants_.lambda2 * phi_accel) / constants_.lambda1;
  // Eq. 19, plus the model's ball-body friction at the motor rate (all that is known is used).
  const double theta_rate = v_mps / constants_.radius_m - phi_rate;
  // The plant's series, not the library's sin and cos: within 4 ulps of them (test) and cheaper,
  // for both axes at once.
  detail::LeanPair sin_phi, cos_phi;
  detail::lean_sin_cos(detail::LeanPair::Constant(phi), sin_phi, cos_phi);
  return constants_.alpha * theta_accel + (constants_.alpha + constants_.beta * cos_phi(0)) * phi_accel -
         constants_.beta * sin_phi(0) * phi_rate * phi_rate + viscous_friction_nms_ * theta_rate +
         coulomb_torque_nm(theta_rate);
}

double Controller::coulomb_torque_nm(double theta_rate_radps) const {
  // The plant's own smoothing: the compensation cancels the friction only with the same width.
  return coulomb_friction_nm_ * smooth_sign(theta_rate_radps, PlantOptions{}.coulomb_smoothing_radps);
}

double Controller::balancer(int axis, double lean_command, double lean_rate_command, const AxisState& m,
                            double feedforward_nm, double dt, bool& saturated) {
  const double error = lean_command - m.lean_rad;
  const double pd = gains_.lean_p * error + gains_.lean_d * (lean_rate_command - m.lean_rate_radps) + feedforward_nm;
  const double step = gains_.lean_i * error * dt;
  const double unsaturated = pd + gains_.lean_i * lean_integral_[axis];
  // Conditional integration: while the torque is saturated, the integrator may only unwind.
  const bool winding = std::abs(unsaturated) >= max_torque_nm_ && step * unsaturated > 0.0;
  if (!winding) lean_integral_[axis] += error * dt;
  return saturate(pd + gains_.lean_i * lean_integral_[axis], saturated);
}

double Controller::saturate(double torque_nm, bool& saturated) const {
  saturated = saturated || std::abs(torque_nm) > max_torque_nm_;
  return std::clamp(torque_nm, -max_torque_nm_, max_torque_nm_);
}

double Controller::lqr_torque(const AxisState& r, const AxisState& m) const {
  const Eigen::Vector4d error(m.x_m - r.x_m, m.v_mps - r.v_mps, m.lean_rad - r.lean_rad,
                              m.lean_rate_radps - r.lean_rate_radps);
  // The Coulomb friction at the ball's measured speed, not the planned one: where the plan creeps on
  // one axis (mm/s) the friction's steep smoothed sign holds the ball back, and the LQR, without an
  // integrator, would lag by centimetres. The planned lean rate stands in for the
  // measured one, which carries the IMU's noise. (The viscous term stays at the planned speed: the
  // LQR's linear model has it, and its gains answer for the rest.)
  const auto coulomb_nm = [&](double v_mps) {
    return coulomb_torque_nm(v_mps / constants_.radius_m - r.lean_rate_radps);
  };
  return model_torque(r.lean_rad, r.lean_rate_radps, r.lean_accel_radps2, r.v_mps) + coulomb_nm(m.v_mps) -
         coulomb_nm(r.v_mps) - lqr_gain_.dot(error);
}

ControlOutput Controller::update(const PlanarState& measured, const PlanarState& reference,
                                 double lean_command_limit_rad, double dt_s) {
  const AxisState* m[2] = {&measured.x, &measured.y};
  ControlOutput out;
  if (kind_ == ControllerKind::kInverseDynamics) {
    const double g = constants_.gravity_mps2;
    for (int axis = 0; axis < 2; ++axis) {
      const FlatJet want = to_flat(constants_, reference[axis]);
      const FlatJet have = to_flat(constants_, *m[axis]);
      // nu is the commanded S'''' (phi'' = nu / g): the paper's "g S^(4)" would scale the feed-forward by g.
      double nu = want[4];
      for (int j = 0; j < 4; ++j) nu += gains_.flat[j] * (want[j] - have[j]);
      out.torque_nm[axis] = saturate(model_torque(m[axis]->lean_rad, m[axis]->lean_rate_radps, nu / g, m[axis]->v_mps),
                                     out.torque_saturated);
    }
    return out;
  }
  if (kind_ == ControllerKind::kLqr) {
    for (int axis = 0; axis < 2; ++axis)
      out.torque_nm[axis] = saturate(lqr_torque(reference[axis], *m[axis]), out.torque_saturated);
    return out;
  }
  std::array<double, 2> lean_command{reference[0].lean_rad, reference[1].lean_rad};
  if (kind_ == ControllerKind::kCascaded) {
    // Errors of the flat output's position (r/lambda1) S = x + (r/lambda1)(lambda2 - lambda1) phi, whose
    // acceleration is exactly (r g / lambda1) phi: feeding back the ball position itself would bring in
    // the non-minimum-phase zero (the ball rolls back to lean forward) and destabilize the PD.
    const double to_position = constants_.radius_m / constants_.lambda1;
    for (int axis = 0; axis < 2; ++axis) {
      const FlatJet want = to_flat(constants_, reference[axis]);
      const FlatJet have = to_flat(constants_, *m[axis]);
      lean_command[axis] +=
          gains_.position_p * to_position * (want[0] - have[0]) + gains_.velocity_p * to_position * (want[1] - have[1]);
    }
  }
  // Squares compared first: the square root (on the way to every torque) only when the lean is cut.
  const double combined_squared = lean_command[0] * lean_command[0] + lean_command[1] * lean_command[1];
  if (combined_squared > lean_command_limit_rad * lean_command_limit_rad) {
    const double combined = std::sqrt(combined_squared);
    for (double& l : lean_command) l *= lean_command_limit_rad / combined;
    out.lean_saturated = true;
  }
  for (int axis = 0; axis < 2; ++axis) {
    double feedforward_nm = 0.0;
    if (kind_ == ControllerKind::kCascaded && torque_feedforward_ > 0.0) {
      // The plan's own torque (Eq. 19 at the reference): the PID is left with the errors alone.
      const AxisState& r = reference[axis];
      feedforward_nm = torque_feedforward_ * model_torque(r.lean_rad, r.lean_rate_radps, r.lean_accel_radps2, r.v_mps);
    }
    out.torque_nm[axis] = balancer(axis, lean_command[axis], reference[axis].lean_rate_radps, *m[axis], feedforward_nm,
                                   dt_s, out.torque_saturated);
  }
  return out;
}

}  // namespace flatnav
