#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../test_support.hpp"
#include "flatnav/primitives/flat_map.hpp"
#include "flatnav/primitives/segment.hpp"

namespace flatnav {
namespace {

AxisState random_state(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return {3 * u(rng), u(rng), 0.1 * u(rng), 0.3 * u(rng), u(rng)};
}

TEST(FlatMap, StateToFlatAndBackIsTheIdentity) {
  const FlatConstants k = test::cmu();
  std::mt19937 rng(1);
  for (int i = 0; i < 100; ++i) {
    const AxisState s = random_state(rng);
    const AxisState back = from_flat(k, to_flat(k, s));
    EXPECT_NEAR(back.x_m, s.x_m, 1e-12);
    EXPECT_NEAR(back.v_mps, s.v_mps, 1e-12);
    EXPECT_NEAR(back.lean_rad, s.lean_rad, 1e-14);
    EXPECT_NEAR(back.lean_rate_radps, s.lean_rate_radps, 1e-14);
    EXPECT_NEAR(back.lean_accel_radps2, s.lean_accel_radps2, 1e-14);
  }
}

TEST(FlatMap, FlatOutputIsLambdaCombinationOfBallAndLeanAngles) {
  // Eq. 11: S = lambda1 theta + lambda2 phi, with theta = x / r - phi.
  const FlatConstants k = test::cmu();
  std::mt19937 rng(2);
  for (int i = 0; i < 20; ++i) {
    const AxisState s = random_state(rng);
    const double theta = s.x_m / k.radius_m - s.lean_rad;
    const FlatJet jet = to_flat(k, s);
    EXPECT_NEAR(jet[0], k.lambda1 * theta + k.lambda2 * s.lean_rad, 1e-12);
    EXPECT_NEAR(jet[2], k.gravity_mps2 * s.lean_rad, 1e-14);  // Eq. 13
    EXPECT_NEAR(ball_angle_rad(k, jet), theta, 1e-12);
    EXPECT_NEAR(evaluate(k, Quantity::kBallAngleRate, jet), s.v_mps / k.radius_m - s.lean_rate_radps, 1e-12);
  }
}

TEST(FlatMap, AnySmoothFlatOutputSatisfiesTheLinearizedInternalDynamics) {
  // Take an arbitrary nonic S(t), map it to theta(t), phi(t), differentiate those
  // numerically, and check lambda1 theta'' + lambda2 phi'' = g phi (Eq. 10).
  const FlatConstants k = test::cmu();
  Segment seg{{0.1, 0.4, -0.3, 0.9, 0.2, -0.7, 0.5, 0.1, -0.2, 0.05}, 2.0};
  auto state_at = [&](double t) { return from_flat(k, seg.jet(t)); };
  EXPECT_LT(test::internal_dynamics_residual(k, state_at, 0.1, 1.9, 0.1, 1e-3), 1e-8);
}

TEST(FlatMap, BallPositionIsRadiusTimesBallPlusLean) {
  const FlatConstants k = test::cmu();
  const FlatJet jet{0.3, -0.2, 0.4, 0.1, -0.5};
  const AxisState s = from_flat(k, jet);
  EXPECT_NEAR(s.x_m, k.radius_m * (ball_angle_rad(k, jet) + s.lean_rad), 1e-14);
}

TEST(FlatMap, NonlinearTorqueReducesToLinearAtZeroLeanAndDiffersWithLean) {
  const FlatConstants k = test::cmu();
  const double g = k.gravity_mps2;
  const FlatJet upright{0.0, 0.0, 0.0, 0.3, 0.8};
  EXPECT_NEAR(torque_nonlinear_nm(k, upright), torque_linear_nm(k, upright), 1e-12);
  // At a lean phi the difference is beta (cos phi - 1) phi'' - beta sin(phi) phi'^2.
  const FlatJet leaning{0.0, 0.0, g * 0.2, g * 0.5, g * 0.8};
  const double expected = k.beta * (std::cos(0.2) - 1.0) * 0.8 - k.beta * std::sin(0.2) * 0.25;
  EXPECT_NEAR(torque_nonlinear_nm(k, leaning) - torque_linear_nm(k, leaning), expected, 1e-12);
}

TEST(FlatMap, LinearTorqueIsEquationEightWithNumericalBallAcceleration) {
  const FlatConstants k = test::cmu();
  Segment seg{{0.0, 0.1, 0.3, -0.2, 0.6, -0.4, 0.2, 0.1, -0.1, 0.02}, 1.5};
  const double h = 1e-3, t = 0.7;
  auto theta = [&](double tt) { return ball_angle_rad(k, seg.jet(tt)); };
  const double theta_accel =
      (-theta(t + 2 * h) + 16 * theta(t + h) - 30 * theta(t) + 16 * theta(t - h) - theta(t - 2 * h)) / (12 * h * h);
  const double phi_accel = seg.derivative(t, 4) / k.gravity_mps2;
  EXPECT_NEAR(torque_linear_nm(k, seg.jet(t)), k.alpha * theta_accel + (k.alpha + k.beta) * phi_accel, 1e-6);
}

}  // namespace
}  // namespace flatnav
