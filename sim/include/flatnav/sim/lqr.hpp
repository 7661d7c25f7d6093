#pragma once
// The LQR balancer's design: the linearized planar model of one axis, held
// over a control period (zero-order hold), and the discrete algebraic Riccati
// equation solved for the state feedback. State z = (ball position x, ball
// velocity v, lean phi, lean rate phi') of one axis, input the drive torque.
// The ball-body viscous friction is in the model; the Coulomb term is not
// linear and is left to the torque feed-forward.

#include <Eigen/Core>

#include "flatnav/primitives/robot.hpp"

namespace flatnav {

/// z[k+1] = A z[k] + B u[k] for one axis, z = (x_m, v_mps, phi_rad, phi_rate_radps), u in N m.
struct AxisLinearModel {
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();
  Eigen::Vector4d b = Eigen::Vector4d::Zero();
};

/// The continuous linearization around upright rest (Eqs. 8-9 with viscous friction) as z' = A z + B u.
[[nodiscard]] AxisLinearModel continuous_axis_model(const Robot& robot);

/// The continuous model held constant over dt_s (the exact zero-order-hold discretization).
[[nodiscard]] AxisLinearModel discrete_axis_model(const Robot& robot, double dt_s);

enum class DareStatus {
  kConverged,     ///< P is the stabilizing solution: the doubling step changed it by under 1e-13 relative,
                  ///< it satisfies the equation to 1e-8 relative, and A - B K has its poles inside the unit circle.
  kNotConverged,  ///< No stabilizing solution was found (the pair is not stabilizable, or not detectable).
  kNotFinite,     ///< A weight or the model is not finite.
};

/// "converged", "not converged", "not finite".
[[nodiscard]] constexpr const char* to_string(DareStatus status) {
  switch (status) {
    case DareStatus::kConverged: return "converged";
    case DareStatus::kNotConverged: return "not converged";
    case DareStatus::kNotFinite: return "not finite";
  }
  return "unknown";
}

/// The stabilizing solution P of P = A'PA - A'PB (R + B'PB)^-1 B'PA + Q and its gain K = (R + B'PB)^-1 B'PA
/// (u = -K z), by the structure-preserving doubling algorithm (quadratic convergence).
struct DareSolution {
  DareStatus status = DareStatus::kNotConverged;
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  Eigen::RowVector4d k = Eigen::RowVector4d::Zero();
  int iterations = 0;
};

[[nodiscard]] DareSolution solve_dare(const AxisLinearModel& model, const Eigen::Matrix4d& q, double r);

/// The robot's LQR design at its control rate: Q and R from its lqr_* scales (Bryson's rule).
[[nodiscard]] DareSolution lqr_design(const Robot& robot);

/// |eigenvalues| of A - B K: all below 1 when the loop is stable.
[[nodiscard]] Eigen::Vector4d closed_loop_pole_magnitudes(const AxisLinearModel& model, const Eigen::RowVector4d& k);

}  // namespace flatnav
