#pragma once
// The flat map of the linearized planar ballbot, both ways (Eqs. 11-17), and
// the feed-forward torque (Eq. 19 nonlinear, Eq. 8 linear).
//
// Conventions (docs/method.md): phi is the lean, positive toward +x;
// theta is the ball angle relative to the body; the contact point is
// x = r (theta + phi). Every state quantity at an instant is a linear function
// of the flat-output jet (S, S', S'', S''', S'''') there.

#include <array>
#include <cmath>

#include "flatnav/primitives/robot_model.hpp"

namespace flatnav {

/// Derivatives 0..4 of the flat output S with respect to time: S (m), S' (m/s), ... S'''' (m/s^4).
using FlatJet = std::array<double, 5>;

/// The state of one planar axis at one instant, with the lean's acceleration.
struct AxisState {
  double x_m = 0.0;                ///< Ball contact position.
  double v_mps = 0.0;              ///< Ball contact velocity.
  double lean_rad = 0.0;           ///< Body lean phi; positive accelerates toward +x.
  double lean_rate_radps = 0.0;    ///< phi'
  double lean_accel_radps2 = 0.0;  ///< phi''
};

/// The planar ballbot's state: both axes.
struct PlanarState {
  AxisState x;
  AxisState y;

  /// Axis 0 is x, axis 1 is y: for code that treats both axes alike.
  [[nodiscard]] const AxisState& operator[](int axis) const { return axis == 0 ? x : y; }
  [[nodiscard]] AxisState& operator[](int axis) { return axis == 0 ? x : y; }
};

/// Every component of both axes is finite.
[[nodiscard]] inline bool finite(const PlanarState& s) {
  for (const AxisState* a : {&s.x, &s.y}) {
    if (!(std::isfinite(a->x_m) && std::isfinite(a->v_mps) && std::isfinite(a->lean_rad) &&
          std::isfinite(a->lean_rate_radps) && std::isfinite(a->lean_accel_radps2)))
      return false;
  }
  return true;
}

/// Standing still, upright, at a position.
[[nodiscard]] inline PlanarState at_rest(const std::array<double, 2>& position_m) {
  return {{position_m[0], 0.0, 0.0, 0.0, 0.0}, {position_m[1], 0.0, 0.0, 0.0, 0.0}};
}

/// The quantities a condition can fix. Each is a linear function of the flat jet.
enum class Quantity {
  kPosition,       ///< x, m
  kVelocity,       ///< x', m/s
  kLean,           ///< phi, rad
  kLeanRate,       ///< phi', rad/s
  kLeanAccel,      ///< phi'', rad/s^2
  kFlatOutput,     ///< S, m
  kBallAngle,      ///< theta (ball relative to body), rad
  kBallAngleRate,  ///< theta', rad/s
};

/// Weights w with  quantity = sum_j w[j] * S^(j).
[[nodiscard]] FlatJet jet_weights(const FlatConstants& k, Quantity quantity);

/// The value of a quantity given the jet.
[[nodiscard]] double evaluate(const FlatConstants& k, Quantity quantity, const FlatJet& jet);

/// State -> flat jet (Eq. 11 and its derivatives, with S'' = g phi).
[[nodiscard]] FlatJet to_flat(const FlatConstants& k, const AxisState& state);

/// Flat jet -> state (Eqs. 16-17 and x = r (theta + phi)).
[[nodiscard]] AxisState from_flat(const FlatConstants& k, const FlatJet& jet);

/// Ball angle relative to the body, theta = (S - lambda2 S''/g) / lambda1, rad.
[[nodiscard]] double ball_angle_rad(const FlatConstants& k, const FlatJet& jet);

/// theta'' = (S'' - lambda2 S''''/g) / lambda1, rad/s^2.
[[nodiscard]] double ball_angle_accel_radps2(const FlatConstants& k, const FlatJet& jet);

/// Feed-forward torque of Eq. 19 (nonlinear in the lean), N m.
[[nodiscard]] double torque_nonlinear_nm(const FlatConstants& k, const FlatJet& jet);

/// Feed-forward torque of Eq. 8 (linearized), N m.
[[nodiscard]] double torque_linear_nm(const FlatConstants& k, const FlatJet& jet);

}  // namespace flatnav
