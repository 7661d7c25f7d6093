#include <gtest/gtest.h>

#include <cmath>

#include "flatnav/primitives/robot_model.hpp"

namespace flatnav {
namespace {

TEST(RobotModel, CmuDefaultsAreValid) { EXPECT_TRUE(RobotModel{}.validate().valid()); }

TEST(RobotModel, DerivedConstantsMatchTheDocumentedMagnitudes) {
  const FlatConstants k = flat_constants(RobotModel{});
  // method.md: lambda1 about 0.123 m, lambda2 about 1.27 m for the CMU ballbot.
  EXPECT_NEAR(k.lambda1, 0.123, 0.001);
  EXPECT_NEAR(k.lambda2, 1.27, 0.01);
  EXPECT_GT(k.alpha * k.gamma, k.beta * k.beta);
}

TEST(RobotModel, LinearizedInternalDynamicsFollowFromTheNonlinearSecondRow) {
  // Eq. 7 (corrected): (a + b cos p) th'' + (a + c + 2 b cos p) p'' - b sin(p) p'^2 - (b g / r) sin p = 0.
  // For small p it must reduce to lambda1 th'' + lambda2 p'' = g p.
  const RobotModel m;
  const FlatConstants k = flat_constants(m);
  const double phi = 1e-6, phi_accel = 0.37;
  // Solve the nonlinear row for th'' and check the linear relation.
  const double c = std::cos(phi), s = std::sin(phi);
  const double theta_accel =
      ((k.beta * m.gravity_mps2 / m.ball_radius_m) * s - (k.alpha + k.gamma + 2 * k.beta * c) * phi_accel) /
      (k.alpha + k.beta * c);
  EXPECT_NEAR(k.lambda1 * theta_accel + k.lambda2 * phi_accel, m.gravity_mps2 * phi, 1e-9);
}

TEST(RobotModel, RejectsNonPositiveMass) {
  RobotModel m;
  m.body_mass_kg = 0.0;
  EXPECT_NE(m.validate().problem.find("body_mass_kg"), std::string::npos);
  m = RobotModel{};
  m.ball_mass_kg = -1.0;
  EXPECT_NE(m.validate().problem.find("ball_mass_kg"), std::string::npos);
}

TEST(RobotModel, RejectsNaNAndInfinity) {
  RobotModel m;
  m.ball_radius_m = std::nan("");
  EXPECT_NE(m.validate().problem.find("ball_radius_m"), std::string::npos);
  m = RobotModel{};
  m.body_inertia_kgm2 = INFINITY;
  EXPECT_NE(m.validate().problem.find("body_inertia_kgm2"), std::string::npos);
}

TEST(RobotModel, RejectsASingularMassMatrix) {
  // Point masses with no rotational inertia: alpha*gamma == beta^2.
  RobotModel m;
  m.ball_inertia_kgm2 = 0.0;
  m.body_inertia_kgm2 = 0.0;
  m.ball_mass_kg = 1e-300;
  EXPECT_NE(m.validate().problem.find("alpha*gamma"), std::string::npos);
}

TEST(RobotModel, RejectsNonPositiveLimits) {
  RobotModel m;
  m.lean_limit_rad = 0.0;
  EXPECT_FALSE(m.validate().valid());
  m = RobotModel{};
  m.control_rate_hz = -500;
  EXPECT_FALSE(m.validate().valid());
}

}  // namespace
}  // namespace flatnav
