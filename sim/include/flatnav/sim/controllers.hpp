#pragma once
// The three controllers, each run at the control rate on the measured state
// (position, velocity, lean, lean rate per axis) and a reference state.
//
// Gains come from the robot's design knobs by pole placement on the linearized
// model (see controller_gains):
//  - the lean subsystem is phi'' = a phi + b tau with a = alpha beta g / (r D),
//    b = -(alpha + beta) / D, D = alpha gamma - beta^2; the lean PID puts all
//    three closed-loop poles at -balancer_bandwidth;
//  - with the balancer much faster, the flat output's position (r/lambda1) S has
//    acceleration c phi, c = r g / lambda1; the position PD on its errors gives
//    s^2 + 2 zeta w s + w^2, w = position_bandwidth;
//  - inverse dynamics makes S'''' = nu, and nu = g S''''_ref + K e puts the four
//    poles of the flat-output error at -inverse_dynamics_bandwidth;
//  - the LQR balancer's gains come from the discrete Riccati equation (sim/lqr.hpp)
//    with the robot's lqr_* weights.
//
// Every controller that commands a lean (cascaded, feed-forward) keeps the
// combined command within the limit it is given, and its balancer's integrator
// stops winding while the torque is saturated; each update says whether either
// limit acted.

#include <array>

#include <Eigen/Core>

#include "flatnav/primitives/flat_map.hpp"
#include "flatnav/primitives/robot.hpp"

namespace flatnav {

enum class ControllerKind {
  kCascaded,         ///< Lean PID (balancer) inside, position PD outside, plan lean as feed-forward.
  kInverseDynamics,  ///< Eq. 19 with phi'' = nu / g, nu = g S''''_ref + K e.
  kFeedforward,      ///< The balancer tracking the plan's lean alone (the paper's experiments).
  kLqr,              ///< Full-state feedback from the discrete Riccati equation, plus the plan's torque
                     ///< (its Coulomb friction at the measured ball speed).
};

struct ControllerGains {
  double lean_p = 0.0, lean_i = 0.0, lean_d = 0.0;  ///< N m per rad, per rad s, per rad/s.
  double position_p = 0.0;                          ///< rad of lean per m of position error.
  double velocity_p = 0.0;                          ///< rad of lean per m/s of velocity error.
  std::array<double, 4> flat{};                     ///< K on (S, S', S'', S''') errors.
};

[[nodiscard]] ControllerGains controller_gains(const Robot& robot);

/// One control period's output.
struct ControlOutput {
  std::array<double, 2> torque_nm{};  ///< Within +-max_torque_nm.
  bool lean_saturated = false;        ///< The commanded lean was cut back to the limit.
  bool torque_saturated = false;      ///< A torque was cut back to max_torque_nm (the lean PID's integrator
                                      ///< then only unwinds).
};

/// A controller for both axes; owns the balancer's integrators (the only state).
class Controller {
 public:
  Controller(ControllerKind kind, const Robot& robot);

  /// Torques [x, y] for this control period. `lean_command_limit_rad` bounds the combined lean a
  /// lean-commanding controller asks for (the LQR and inverse dynamics command torque directly).
  ControlOutput update(const PlanarState& measured, const PlanarState& reference, double lean_command_limit_rad,
                       double dt_s);

  void reset();
  [[nodiscard]] ControllerKind kind() const { return kind_; }
  [[nodiscard]] const ControllerGains& gains() const { return gains_; }

 private:
  /// The lean PID plus `feedforward_nm`, saturated; the integrator holds while saturation would wind it.
  double balancer(int axis, double lean_command, double lean_rate_command, const AxisState& m, double feedforward_nm,
                  double dt_s, bool& saturated);
  [[nodiscard]] double lqr_torque(const AxisState& reference, const AxisState& m) const;
  /// The torque within +-max_torque_nm; sets `saturated` when it had to be cut back.
  [[nodiscard]] double saturate(double torque_nm, bool& saturated) const;
  /// Eq. 19: the torque that gives lean acceleration phi_accel at lean phi, lean rate phi_rate and ball
  /// speed v (the internal dynamics fix theta''), with the model's ball-body friction.
  [[nodiscard]] double model_torque(double phi, double phi_rate, double phi_accel, double v_mps) const;
  /// The model's ball-body Coulomb friction at the motor rate theta' (smoothed as in the plant).
  [[nodiscard]] double coulomb_torque_nm(double theta_rate_radps) const;

  ControllerKind kind_;
  FlatConstants constants_;
  ControllerGains gains_;
  double viscous_friction_nms_;
  double coulomb_friction_nm_;
  double torque_feedforward_;
  double max_torque_nm_;
  Eigen::RowVector4d lqr_gain_ = Eigen::RowVector4d::Zero();
  std::array<double, 2> lean_integral_{};
};

}  // namespace flatnav
