#pragma once
// The planar ballbot model: physical parameters, their validation, and the
// constants the flat map is built from (alpha, beta, gamma, lambda1, lambda2).

#include <string>

#include "flatnav/primitives/status.hpp"

namespace flatnav {

/// Physical parameters of a ballbot, SI units and radians. Defaults are the CMU ballbot.
struct RobotModel {
  double ball_radius_m = 0.1058;
  double ball_mass_kg = 2.44;
  double ball_inertia_kgm2 = 0.0174;
  double body_mass_kg = 51.66;
  double body_inertia_kgm2 = 12.59;  ///< About the body's centre of mass.
  double body_com_height_m = 0.69;   ///< Body centre of mass above the ball centre (l).
  double gravity_mps2 = 9.81;
  double footprint_radius_m = 0.25;              ///< Radius of the round body seen from above, for collision checks.
  double lean_limit_rad = 0.087266462599716479;  ///< 5 degrees: normal operation.
  double emergency_lean_limit_rad = 0.17453292519943295;  ///< 10 degrees: recovery only.
  double speed_limit_mps = 1.0;
  double control_rate_hz = 500.0;
  double viscous_friction_nms = 3.68;  ///< Ball-body viscous friction, torque per rad/s.
  double coulomb_friction_nm = 3.82;   ///< Ball-body Coulomb friction torque.
  double height_m = 1.5;               ///< Overall height above the floor, for 3-D maps.
  double max_torque_nm = 150.0;        ///< Drive torque saturation per axis (an assumption: no published
                                       ///< figure; it leaves room over the ~55 N m friction at 1.5 m/s).
  // Controller design knobs (sim/controllers.hpp turns them into gains by pole placement).
  double balancer_bandwidth_radps = 12.0;  ///< Inner lean PID: triple closed-loop pole.
  double position_bandwidth_radps = 1.2;   ///< Outer position PD: natural frequency (below the
                                           ///< non-minimum-phase zero, sqrt(g / (lambda2 - lambda1))).
  double position_damping_ratio = 0.9;
  double inverse_dynamics_bandwidth_radps = 2.0;  ///< Flat-output error: quadruple closed-loop pole.
  /// Cascaded controller: the share of the plan's torque (Eq. 19 at the reference state) added to the
  /// lean PID's, 0 to 1. With all of it the PID only corrects errors and the executed lean follows the
  /// plan's (bench/tracking_on_plans measures both); 0: the PID alone.
  double torque_feedforward = 1.0;
  /// LQR balancer (`--controller lqr`): the weights of the discrete Riccati design as the deviation
  /// of each state, and of the torque, that is worth one unit of cost (Bryson's rule: Q and R are
  /// diagonal, each entry 1 / scale^2). Smaller is tighter. State: ball position and velocity, lean
  /// and lean rate of one axis, as errors from the plan. The defaults trade tracking against the
  /// lean a push provokes: a tighter position scale tracks closer but leans past the emergency limit
  /// when pushed (`flatnav campaign --controllers lqr` measures both).
  double lqr_position_m = 0.07;
  double lqr_velocity_mps = 0.3;
  double lqr_lean_rad = 0.005;
  double lqr_lean_rate_radps = 0.05;
  double lqr_torque_nm = 10.0;

  /// kOk when the parameters describe a physical robot, else kInvalidInput and what is wrong
  /// (non-positive masses or lengths, negative inertias, NaN, alpha*gamma <= beta^2, ...).
  [[nodiscard]] Validation validate() const;

 private:
  [[nodiscard]] std::string first_problem() const;
};

/// Constants of the linearized planar model (Eqs. 6-10), derived from a RobotModel.
struct FlatConstants {
  double alpha = 0.0;    ///< I_ball + (m_ball + m_body) r^2
  double beta = 0.0;     ///< m_body r l
  double gamma = 0.0;    ///< I_body + m_body l^2
  double lambda1 = 0.0;  ///< r (alpha/beta + 1), m
  double lambda2 = 0.0;  ///< (r/beta)(alpha + gamma + 2 beta), m
  double radius_m = 0.0;
  double gravity_mps2 = 0.0;
};

/// The derived constants. Precondition: model.validate().valid().
[[nodiscard]] FlatConstants flat_constants(const RobotModel& model);

}  // namespace flatnav
