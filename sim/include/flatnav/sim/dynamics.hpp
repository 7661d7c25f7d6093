#pragma once
// The nonlinear planar ballbot, one model per axis (x and y decouple, as in
// the paper). Coordinates: theta, the ball angle relative to the body (the
// motor angle), and phi, the lean. Ball contact x = r (theta + phi).
//
//   [a        a + b c      ] [theta'']   [tau - D(theta') + b s phi'^2  ]
//   [a + b c  a + g + 2 b c] [phi''  ] = [b s phi'^2 + (b g0 / r) s     ]
//
// with a = alpha, b = beta, g = gamma, c = cos phi, s = sin phi (method.md),
// D the ball-body friction: viscous plus Coulomb, its sign smoothed as
// w / sqrt(w^2 + eps^2) (cheaper than tanh, same shape).

#include <array>
#include <cmath>

#include "flatnav/primitives/flat_map.hpp"
#include "flatnav/primitives/robot.hpp"

namespace flatnav {

struct PlantAxis {
  double theta_rad = 0.0;
  double phi_rad = 0.0;
  double theta_rate_radps = 0.0;
  double phi_rate_radps = 0.0;
};

/// Both axes: [x axis, y axis].
using PlantState = std::array<PlantAxis, 2>;

struct PlantOptions {
  bool linearized = false;  ///< sin phi ~ phi, cos phi ~ 1, no phi'^2 terms (Eqs. 8-9).
  bool friction = true;
  double coulomb_smoothing_radps = 0.05;  ///< Width of the Coulomb term's smoothed sign.
};

/// A plant built from a robot model: its constants and options.
struct Plant {
  FlatConstants constants;
  double viscous_friction_nms = 0.0;
  double coulomb_friction_nm = 0.0;
  double max_torque_nm = 0.0;
  PlantOptions options;

  explicit Plant(const Robot& robot, const PlantOptions& options = {});

  /// (theta'', phi'') of one axis under drive torque tau (already saturated).
  [[nodiscard]] std::array<double, 2> accelerations(const PlantAxis& s, double tau_nm) const;

  /// One RK4 step of dt with the torques held; torques are saturated to max_torque_nm first.
  void step(PlantState& state, const std::array<double, 2>& torques_nm, double dt_s) const;

  /// `steps` RK4 steps of dt each with the torques held: step() that many times, without leaving
  /// the two-axis registers between steps.
  void advance(PlantState& state, const std::array<double, 2>& torques_nm, double dt_s, int steps) const;

  /// Kinetic plus potential energy of one axis (J), the body's potential measured from the ball centre.
  [[nodiscard]] double energy_j(const PlantAxis& s) const;
};

/// The smoothed sign of the Coulomb friction: w / sqrt(w^2 + eps^2).
[[nodiscard]] inline double smooth_sign(double w, double eps) { return w / std::sqrt(w * w + eps * eps); }

/// Ball contact position, velocity, lean, lean rate (lean acceleration unknown: 0).
[[nodiscard]] AxisState observed_state(const FlatConstants& k, const PlantAxis& s);

/// The plant state that shows this ball position, velocity, lean and lean rate.
[[nodiscard]] PlantAxis plant_from_state(const FlatConstants& k, const AxisState& s);

}  // namespace flatnav
