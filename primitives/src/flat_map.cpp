#include "flatnav/primitives/flat_map.hpp"

#include <cmath>

namespace flatnav {

FlatJet jet_weights(const FlatConstants& k, Quantity quantity) {
  const double g = k.gravity_mps2;
  const double to_x = k.radius_m / k.lambda1;  // x = (r/l1) (S + (l1 - l2) S''/g)
  const double lean_coupling = (k.lambda1 - k.lambda2) / g;
  switch (quantity) {
    case Quantity::kPosition: return {to_x, 0.0, to_x * lean_coupling, 0.0, 0.0};
    case Quantity::kVelocity: return {0.0, to_x, 0.0, to_x * lean_coupling, 0.0};
    case Quantity::kLean: return {0.0, 0.0, 1.0 / g, 0.0, 0.0};
    case Quantity::kLeanRate: return {0.0, 0.0, 0.0, 1.0 / g, 0.0};
    case Quantity::kLeanAccel: return {0.0, 0.0, 0.0, 0.0, 1.0 / g};
    case Quantity::kFlatOutput: return {1.0, 0.0, 0.0, 0.0, 0.0};
    case Quantity::kBallAngle: return {1.0 / k.lambda1, 0.0, -k.lambda2 / (g * k.lambda1), 0.0, 0.0};
    case Quantity::kBallAngleRate: return {0.0, 1.0 / k.lambda1, 0.0, -k.lambda2 / (g * k.lambda1), 0.0};
  }
  return {};
}

double evaluate(const FlatConstants& k, Quantity quantity, const FlatJet& jet) {
  const FlatJet w = jet_weights(k, quantity);
  double value = 0.0;
  for (int j = 0; j < 5; ++j) value += w[j] * jet[j];
  return value;
}

FlatJet to_flat(const FlatConstants& k, const AxisState& s) {
  const double g = k.gravity_mps2;
  const double coupling = k.lambda1 - k.lambda2;
  // Inverting x = (r/l1)(S + (l1 - l2) phi) with S'' = g phi.
  return {k.lambda1 * s.x_m / k.radius_m - coupling * s.lean_rad,
          k.lambda1 * s.v_mps / k.radius_m - coupling * s.lean_rate_radps, g * s.lean_rad, g * s.lean_rate_radps,
          g * s.lean_accel_radps2};
}

AxisState from_flat(const FlatConstants& k, const FlatJet& jet) {
  // The weights of jet_weights() written out: this runs every control step of every simulation.
  const double inv_g = 1.0 / k.gravity_mps2, to_x = k.radius_m / k.lambda1, coupling = (k.lambda1 - k.lambda2) * inv_g;
  return {to_x * (jet[0] + coupling * jet[2]), to_x * (jet[1] + coupling * jet[3]), jet[2] * inv_g, jet[3] * inv_g,
          jet[4] * inv_g};
}

double ball_angle_rad(const FlatConstants& k, const FlatJet& jet) { return evaluate(k, Quantity::kBallAngle, jet); }

double ball_angle_accel_radps2(const FlatConstants& k, const FlatJet& jet) {
  return (jet[2] - k.lambda2 * jet[4] / k.gravity_mps2) / k.lambda1;
}

double torque_nonlinear_nm(const FlatConstants& k, const FlatJet& jet) {
  const double g = k.gravity_mps2;
  const double phi = jet[2] / g;
  const double phi_rate = jet[3] / g;
  const double phi_accel = jet[4] / g;
  return k.alpha * ball_angle_accel_radps2(k, jet) + (k.alpha + k.beta * std::cos(phi)) * phi_accel -
         k.beta * std::sin(phi) * phi_rate * phi_rate;
}

double torque_linear_nm(const FlatConstants& k, const FlatJet& jet) {
  return k.alpha * ball_angle_accel_radps2(k, jet) + (k.alpha + k.beta) * jet[4] / k.gravity_mps2;
}

}  // namespace flatnav
