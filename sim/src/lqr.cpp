#include "flatnav/sim/lqr.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>

namespace flatnav {

AxisLinearModel continuous_axis_model(const Robot& robot) {
  const FlatConstants& k = robot.flat();
  // In q = (theta, phi, theta', phi'): M q'' = (tau - c theta', (beta g / r) phi).
  Eigen::Matrix2d mass;
  mass << k.alpha, k.alpha + k.beta, k.alpha + k.beta, k.alpha + k.gamma + 2.0 * k.beta;
  const Eigen::Matrix2d inverse_mass = mass.inverse();
  Eigen::Matrix4d a_q = Eigen::Matrix4d::Zero();
  a_q(0, 2) = a_q(1, 3) = 1.0;
  const double gravity_torque_nm_per_rad = k.beta * k.gravity_mps2 / k.radius_m,
               friction_nms = robot.model().viscous_friction_nms;
  for (int row = 0; row < 2; ++row) {
    a_q(2 + row, 1) = inverse_mass(row, 1) * gravity_torque_nm_per_rad;
    a_q(2 + row, 2) = -inverse_mass(row, 0) * friction_nms;
  }
  Eigen::Vector4d b_q(0.0, 0.0, inverse_mass(0, 0), inverse_mass(1, 0));
  // z = T q: the ball rolls by r (theta + phi).
  Eigen::Matrix4d t = Eigen::Matrix4d::Zero();
  t(0, 0) = t(0, 1) = t(1, 2) = t(1, 3) = k.radius_m;
  t(2, 1) = t(3, 3) = 1.0;
  AxisLinearModel model;
  model.a = t * a_q * t.inverse();
  model.b = t * b_q;
  return model;
}

AxisLinearModel discrete_axis_model(const Robot& robot, double dt_s) {
  const AxisLinearModel c = continuous_axis_model(robot);
  // exp([[A, B], [0, 0]] dt) = [[Ad, Bd], [0, 1]].
  Eigen::Matrix<double, 5, 5> augmented = Eigen::Matrix<double, 5, 5>::Zero();
  augmented.topLeftCorner<4, 4>() = c.a * dt_s;
  augmented.topRightCorner<4, 1>() = c.b * dt_s;
  const Eigen::Matrix<double, 5, 5> held = augmented.exp();
  return {held.topLeftCorner<4, 4>(), held.topRightCorner<4, 1>()};
}

DareSolution solve_dare(const AxisLinearModel& model, const Eigen::Matrix4d& q, double r) {
  DareSolution out;
  if (!model.a.allFinite() || !model.b.allFinite() || !q.allFinite() || !std::isfinite(r) || r <= 0.0) {
    out.status = DareStatus::kNotFinite;
    return out;
  }
  // Structure-preserving doubling: H_k converges to P, as fast as the closed loop squares its poles.
  Eigen::Matrix4d a = model.a, g = model.b * model.b.transpose() / r, h = q;
  const Eigen::Matrix4d identity = Eigen::Matrix4d::Identity();
  constexpr int kMaxIterations = 60;
  for (out.iterations = 1; out.iterations <= kMaxIterations; ++out.iterations) {
    const Eigen::PartialPivLU<Eigen::Matrix4d> w(identity + g * h);
    const Eigen::Matrix4d w_a = w.solve(a), w_g = w.solve(g);
    const Eigen::Matrix4d next_h = h + a.transpose() * h * w_a;
    g = g + a * w_g * a.transpose();
    a = a * w_a;
    const double change = (next_h - h).norm();
    h = 0.5 * (next_h + next_h.transpose());
    if (!h.allFinite()) break;
    if (change <= 1e-13 * h.norm()) {
      out.status = DareStatus::kConverged;
      break;
    }
  }
  if (out.status != DareStatus::kConverged) return out;
  out.p = h;
  const double gain_denominator = r + model.b.dot(h * model.b);
  out.k = (model.b.transpose() * h * model.a) / gain_denominator;
  // Settled is not enough: an unstable mode the input cannot reach also settles the iteration (on a
  // huge P). Only a gain that stabilizes the loop and satisfies the equation is the solution.
  const Eigen::Matrix4d residual =
      model.a.transpose() * h * model.a -
      (model.a.transpose() * h * model.b) * (model.b.transpose() * h * model.a) / gain_denominator + q - h;
  if (!(closed_loop_pole_magnitudes(model, out.k).maxCoeff() < 1.0) || !(residual.norm() <= 1e-8 * h.norm())) {
    out.status = DareStatus::kNotConverged;
  }
  return out;
}

DareSolution lqr_design(const Robot& robot) {
  const RobotModel& model = robot.model();
  const Eigen::Vector4d scales(model.lqr_position_m, model.lqr_velocity_mps, model.lqr_lean_rad,
                               model.lqr_lean_rate_radps);
  const Eigen::Matrix4d q = scales.cwiseInverse().cwiseAbs2().asDiagonal();
  const double r = 1.0 / (model.lqr_torque_nm * model.lqr_torque_nm);
  return solve_dare(discrete_axis_model(robot, robot.control_period_s()), q, r);
}

Eigen::Vector4d closed_loop_pole_magnitudes(const AxisLinearModel& model, const Eigen::RowVector4d& k) {
  const Eigen::Matrix4d closed = model.a - model.b * k;
  return Eigen::EigenSolver<Eigen::Matrix4d>(closed, false).eigenvalues().cwiseAbs();
}

}  // namespace flatnav
