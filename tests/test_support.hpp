#pragma once
// Shared test helpers: robots, problems and an independent dense QP.

#include <Eigen/Dense>
#include <random>

#include "flatnav/io/input_error.hpp"
#include "flatnav/primitives/keyframe.hpp"
#include "flatnav/primitives/segment_qp.hpp"

namespace flatnav::test {

/// A real map copied into the repository (tests/data/maps/, see SOURCES.md there), or the bundled
/// depot map (config/maps/). Tests never read anything outside the repository.
inline std::string data_map(const std::string& name) {
  if (name.rfind("depot.", 0) == 0) return FLATNAV_SOURCE_DIR "/config/maps/" + name;
  return FLATNAV_SOURCE_DIR "/tests/data/maps/" + name;
}

/// The message of the InputError that f throws, or "" when it throws none.
template <typename F>
std::string input_error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

inline FlatConstants cmu() { return flat_constants(RobotModel{}); }

inline KeyframeAxis rest_at(double x_m) { return {x_m, 0.0, 0.0, 0.0, 0.0}; }

inline Keyframe rest_keyframe(double t_s, double x_m, double y_m) { return {t_s, {rest_at(x_m), rest_at(y_m)}}; }

/// The unit-time row of a condition, built here from the monomials and the jet weights.
inline Eigen::Matrix<double, 1, 10> condition_row(const FlatConstants& k, const Condition& c, double duration_s) {
  const FlatJet w = c.general ? c.weights : jet_weights(k, c.quantity);
  Eigen::Matrix<double, 1, 10> row = Eigen::Matrix<double, 1, 10>::Zero();
  for (int j = 0; j < 5; ++j) {
    const Coefficients mono = monomial_derivative_row(c.s, j);
    for (int i = 0; i < 10; ++i) row(i) += w[j] * std::pow(duration_s, -j) * mono[i];
  }
  return row;
}

inline Eigen::MatrixXd condition_matrix(const FlatConstants& k, const AxisProblem& p, double duration_s) {
  Eigen::MatrixXd a(p.size(), 10);
  for (int i = 0; i < p.size(); ++i) a.row(i) = condition_row(k, p[i], duration_s);
  return a;
}

inline Eigen::VectorXd as_vector(const Coefficients& c) { return Eigen::Map<const Eigen::VectorXd>(c.data(), 10); }

/// Crackle cost of unit-time coefficients by Gauss-Legendre quadrature of (d^5 S/ds^5)^2 (exact for degree <= 9).
inline double crackle_by_quadrature(const Coefficients& c, double duration_s) {
  static const double nodes[] = {-0.9739065285171717, -0.8650633666889845, -0.6794095682990244, -0.4333953941292472,
                                 -0.1488743389816312, 0.1488743389816312,  0.4333953941292472,  0.6794095682990244,
                                 0.8650633666889845,  0.9739065285171717};
  static const double weights[] = {0.0666713443086881, 0.1494513491505806, 0.2190863625159820, 0.2692667193099963,
                                   0.2955242247147529, 0.2955242247147529, 0.2692667193099963, 0.2190863625159820,
                                   0.1494513491505806, 0.0666713443086881};
  double sum = 0.0;
  for (int i = 0; i < 10; ++i) {
    const double d5 = unit_derivative(c, 0.5 * (nodes[i] + 1.0), 5);
    sum += 0.5 * weights[i] * d5 * d5;
  }
  return sum * std::pow(duration_s, -9);
}

/// Worst |lambda1 theta'' + lambda2 phi'' - g phi| / g on [t0, t1] (step dt), with
/// theta = x/r - phi taken from the states and second derivatives by a 5-point stencil of step h.
template <typename StateAt>
double internal_dynamics_residual(const FlatConstants& k, StateAt state_at, double t0, double t1, double dt, double h) {
  auto theta = [&](double t) {
    const AxisState s = state_at(t);
    return s.x_m / k.radius_m - s.lean_rad;
  };
  auto phi = [&](double t) { return state_at(t).lean_rad; };
  auto second = [&](auto f, double t) {
    return (-f(t + 2 * h) + 16 * f(t + h) - 30 * f(t) + 16 * f(t - h) - f(t - 2 * h)) / (12 * h * h);
  };
  double worst = 0.0;
  for (double t = t0; t <= t1; t += dt) {
    const double residual = k.lambda1 * second(theta, t) + k.lambda2 * second(phi, t) - k.gravity_mps2 * phi(t);
    worst = std::max(worst, std::abs(residual) / k.gravity_mps2);
  }
  return worst;
}

}  // namespace flatnav::test
