#include "flatnav/sim/dynamics.hpp"

#include <algorithm>
#include <Eigen/Core>
#include <array>
#include <cmath>

namespace flatnav {
namespace {

/// Both axes side by side: each quantity a pair (x, y), so that every operation of the model,
/// division and square root included, runs on both axes at once (two-lane SIMD).
using Pair = Eigen::Array2d;

struct AxisPair {
  Pair theta, phi, theta_rate, phi_rate;
};

/// sum over i of a[i] x^i by Estrin's scheme: pairs of terms first, then pairs of pairs with x^2,
/// x^4, ...: the multiplications of a level are independent, so their latencies overlap, where
/// Horner's rule chains every one of them (the model is latency-bound, not throughput-bound).
template <int Degree>
[[gnu::always_inline]] inline Pair estrin(const Pair& x, const std::array<double, Degree + 1>& a) {
  std::array<Pair, (Degree + 2) / 2> terms;
  int n = Degree + 1;
  for (int i = 0; i < n; i += 2) terms[i / 2] = i + 1 < n ? Pair(a[i] + a[i + 1] * x) : Pair(Pair::Constant(a[i]));
  Pair power = x * x;
  for (n = (n + 1) / 2; n > 1; n = (n + 1) / 2, power = power * power) {
    for (int i = 0; i < n; i += 2) terms[i / 2] = i + 1 < n ? Pair(terms[i] + terms[i + 1] * power) : terms[i];
  }
  return terms[0];
}

/// The Taylor coefficients of sin(phi) / phi and cos(phi) as polynomials in phi^2, to degree D.
template <int D>
constexpr std::array<double, D + 1> series(bool sine) {
  std::array<double, D + 1> a{};
  double factorial = 1.0;  // (2n + 1)! or (2n)!
  for (int n = 0, k = 1; n <= D; ++n) {
    a[n] = (n % 2 ? -1.0 : 1.0) / factorial;
    for (int step = 0; step < 2; ++step, ++k) factorial *= sine ? k + 1 : k;
  }
  return a;
}

/// sin and cos of the leans from their series, correct to double precision: degree 5 in phi^2 up to
/// 0.15 rad (normal driving), 6 up to 0.35 (the robot has fallen at 0.35), 8 up to 0.8; the library
/// beyond. Several times cheaper than the library calls the RK4 stages would otherwise make 32 times
/// a control step.
void lean_sin_cos(const Pair& phi, Pair& sn, Pair& cs) {
  const double largest = phi.abs().maxCoeff();
  if (largest > 0.8) {
    sn = phi.sin(), cs = phi.cos();
    return;
  }
  const Pair p2 = phi * phi;
  if (largest <= 0.15) {
    static constexpr auto kSin = series<5>(true), kCos = series<5>(false);
    sn = phi * estrin<5>(p2, kSin), cs = estrin<5>(p2, kCos);
  } else if (largest <= 0.35) {
    static constexpr auto kSin = series<6>(true), kCos = series<6>(false);
    sn = phi * estrin<6>(p2, kSin), cs = estrin<6>(p2, kCos);
  } else {
    static constexpr auto kSin = series<8>(true), kCos = series<8>(false);
    sn = phi * estrin<8>(p2, kSin), cs = estrin<8>(p2, kCos);
  }
}

/// The model, once: (theta'', phi'') of both axes from the mass matrix, the Coriolis and gravity
/// terms and the ball-body friction, under the (saturated) torques.
void pair_accelerations(const Plant& plant, const AxisPair& p, const Pair& tau, Pair& theta_acc, Pair& phi_acc) {
  const FlatConstants& k = plant.constants;
  const PlantOptions& o = plant.options;
  Pair sn = p.phi, c = Pair::Ones(), centripetal = Pair::Zero(), friction = Pair::Zero();
  if (!o.linearized) {
    lean_sin_cos(p.phi, sn, c);
    centripetal = k.beta * sn * p.phi_rate * p.phi_rate;
  }
  if (o.friction) {
    const double eps2 = o.coulomb_smoothing_radps * o.coulomb_smoothing_radps;
    friction = plant.viscous_friction_nms * p.theta_rate +
               plant.coulomb_friction_nm * p.theta_rate / (p.theta_rate.square() + eps2).sqrt();  // smooth_sign
  }
  const Pair m12 = k.alpha + k.beta * c, m22 = (k.alpha + k.gamma) + (2.0 * k.beta) * c;
  const Pair f1 = tau - friction + centripetal, f2 = centripetal + (k.beta * k.gravity_mps2 / k.radius_m) * sn;
  const Pair inverse_det = 1.0 / (k.alpha * m22 - m12 * m12);
  theta_acc = (m22 * f1 - m12 * f2) * inverse_det;
  phi_acc = (k.alpha * f2 - m12 * f1) * inverse_det;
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
  const Pair tau(std::clamp(torques_nm[0], -max_torque_nm, max_torque_nm),
                 std::clamp(torques_nm[1], -max_torque_nm, max_torque_nm));
  auto derivative = [&](const AxisPair& p) {
    AxisPair d{p.theta_rate, p.phi_rate, Pair(), Pair()};
    pair_accelerations(*this, p, tau, d.theta_rate, d.phi_rate);
    return d;
  };
  auto add = [](const AxisPair& p, const AxisPair& d, double h) {
    return AxisPair{p.theta + h * d.theta, p.phi + h * d.phi, p.theta_rate + h * d.theta_rate, p.phi_rate + h * d.phi_rate};
  };
  AxisPair s{Pair(state[0].theta_rad, state[1].theta_rad), Pair(state[0].phi_rad, state[1].phi_rad),
             Pair(state[0].theta_rate_radps, state[1].theta_rate_radps), Pair(state[0].phi_rate_radps, state[1].phi_rate_radps)};
  const AxisPair k1 = derivative(s);
  const AxisPair k2 = derivative(add(s, k1, dt / 2));
  const AxisPair k3 = derivative(add(s, k2, dt / 2));
  const AxisPair k4 = derivative(add(s, k3, dt));
  s.theta += dt / 6 * (k1.theta + 2 * k2.theta + 2 * k3.theta + k4.theta);
  s.phi += dt / 6 * (k1.phi + 2 * k2.phi + 2 * k3.phi + k4.phi);
  s.theta_rate += dt / 6 * (k1.theta_rate + 2 * k2.theta_rate + 2 * k3.theta_rate + k4.theta_rate);
  s.phi_rate += dt / 6 * (k1.phi_rate + 2 * k2.phi_rate + 2 * k3.phi_rate + k4.phi_rate);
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
