#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "flatnav/sim/detail/lean_series.hpp"
#include "flatnav/sim/dynamics.hpp"

namespace flatnav {
namespace {

TEST(Dynamics, EnergyIsConservedWithoutFrictionOrTorque) {
  const Plant plant(RobotModel{}, PlantOptions{false, false, 0.05});
  PlantState state{PlantAxis{0.0, 0.05, 2.0, -0.1}, PlantAxis{0.0, -0.02, 0.0, 0.05}};
  const double e0 = plant.energy_j(state[0]), e1 = plant.energy_j(state[1]);
  for (int i = 0; i < 10000; ++i) plant.step(state, {0.0, 0.0}, 1e-4);  // 1 s: the robot falls a long way
  EXPECT_GT(std::abs(state[0].phi_rad), 0.2);
  EXPECT_NEAR(plant.energy_j(state[0]), e0, 1e-8 * std::abs(e0));
  EXPECT_NEAR(plant.energy_j(state[1]), e1, 1e-8 * std::abs(e1));
}

TEST(Dynamics, AccelerationsSatisfyBothLagrangeEquations) {
  const RobotModel robot;
  const Plant plant(robot, PlantOptions{false, false, 0.05});
  const FlatConstants& k = plant.constants;
  const PlantAxis s{0.3, 0.12, 1.5, -0.4};
  const double tau = 7.0;
  const auto [theta_acc, phi_acc] = plant.accelerations(s, tau);
  const double c = std::cos(s.phi_rad), sn = std::sin(s.phi_rad), w2 = s.phi_rate_radps * s.phi_rate_radps;
  EXPECT_NEAR(k.alpha * theta_acc + (k.alpha + k.beta * c) * phi_acc - k.beta * sn * w2, tau, 1e-9);
  EXPECT_NEAR((k.alpha + k.beta * c) * theta_acc + (k.alpha + k.gamma + 2 * k.beta * c) * phi_acc - k.beta * sn * w2 -
                  k.beta * robot.gravity_mps2 / robot.ball_radius_m * sn,
              0.0, 1e-9);
}

TEST(Dynamics, AccelerationsSatisfyBothLagrangeEquationsWithFriction) {
  // The friction enters the first equation only: tau - b_v w - C w / sqrt(w^2 + eps^2), w = theta'.
  // Motor rates on both sides of the Coulomb term's smoothing width, and at it.
  const RobotModel robot;
  const Plant plant(robot, PlantOptions{false, true, 0.05});
  const FlatConstants& k = plant.constants;
  ASSERT_GT(robot.coulomb_friction_nm, 0.0);
  ASSERT_GT(robot.viscous_friction_nms, 0.0);
  for (double w : {-3.0, -0.05, 0.0, 0.01, 0.05, 1.5}) {
    const PlantAxis s{0.3, 0.12, w, -0.4};
    const double tau = 7.0;
    const auto [theta_acc, phi_acc] = plant.accelerations(s, tau);
    const double c = std::cos(s.phi_rad), sn = std::sin(s.phi_rad), w2 = s.phi_rate_radps * s.phi_rate_radps;
    const double drive =
        tau - robot.viscous_friction_nms * w - robot.coulomb_friction_nm * w / std::sqrt(w * w + 0.05 * 0.05);
    EXPECT_NEAR(k.alpha * theta_acc + (k.alpha + k.beta * c) * phi_acc - k.beta * sn * w2, drive, 1e-12 * tau) << w;
    EXPECT_NEAR((k.alpha + k.beta * c) * theta_acc + (k.alpha + k.gamma + 2 * k.beta * c) * phi_acc - k.beta * sn * w2 -
                    k.beta * robot.gravity_mps2 / robot.ball_radius_m * sn,
                0.0, 1e-12 * tau)
        << w;
  }
}

TEST(Dynamics, AdvancingNStepsIsNStepsToTheBit) {
  const Plant plant(RobotModel{}, PlantOptions{});
  PlantState one_by_one{PlantAxis{0.1, 0.05, 2.0, -0.1}, PlantAxis{-0.2, -0.02, 0.3, 0.05}};
  PlantState at_once = one_by_one;
  for (int i = 0; i < 4; ++i) plant.step(one_by_one, {3.0, -2.0}, 5e-4);
  plant.advance(at_once, {3.0, -2.0}, 5e-4, 4);
  for (int axis = 0; axis < 2; ++axis) {
    EXPECT_EQ(at_once[axis].theta_rad, one_by_one[axis].theta_rad);
    EXPECT_EQ(at_once[axis].phi_rad, one_by_one[axis].phi_rad);
    EXPECT_EQ(at_once[axis].theta_rate_radps, one_by_one[axis].theta_rate_radps);
    EXPECT_EQ(at_once[axis].phi_rate_radps, one_by_one[axis].phi_rate_radps);
  }
  EXPECT_NE(at_once[0].phi_rad, 0.05);  // it moved
}

/// |got - want| in units in the last place of want.
double ulps(double got, double want) {
  return std::abs(got - want) / (std::nextafter(std::abs(want), 1e300) - std::abs(want));
}

TEST(Dynamics, TheLeanSeriesMatchTheLibraryToAFewUlpsAtEveryLean) {
  // The plant takes sin and cos of both axes' leans from series of three lengths, chosen by the larger
  // lean (to 0.15, 0.35 and 0.8 rad), and from the library beyond. On a dense grid of each range, and
  // with the other axis's lean putting the pair in a longer range, every value must stay within 4
  // ulps of the library's (a series one term short misses by 15 or more).
  double worst = 0.0;
  for (int i = 0; i <= 1600; ++i) {
    const double lean = 1e-4 + i * (0.9 - 1e-4) / 1600;
    for (double other : {0.0, 0.1, 0.3, 0.5, 0.79, 0.81}) {
      for (double sign : {-1.0, 1.0}) {
        const detail::LeanPair phi(sign * lean, other);
        detail::LeanPair sn, cs;
        detail::lean_sin_cos(phi, sn, cs);
        for (int axis = 0; axis < 2; ++axis) {
          worst = std::max({worst, ulps(sn(axis), std::sin(phi(axis))), ulps(cs(axis), std::cos(phi(axis)))});
        }
      }
    }
  }
  EXPECT_LE(worst, 4.0);
}

TEST(Dynamics, AccelerationsSatisfyBothLagrangeEquationsAtEveryLean) {
  // The model with the series, at both ends of every series range: both Lagrange equations (with the
  // library's sin and cos) to rounding.
  const RobotModel robot;
  const Plant plant(robot, PlantOptions{false, false, 0.05});
  const FlatConstants& k = plant.constants;
  for (double lean : {1e-3, 0.1, 0.15, 0.1501, 0.3, 0.35, 0.3501, 0.6, 0.8, 0.8001, 1.2}) {
    for (double sign : {-1.0, 1.0}) {
      const PlantAxis s{0.3, sign * lean, 1.5, -0.4};
      const double tau = 7.0;
      const auto [theta_acc, phi_acc] = plant.accelerations(s, tau);
      const double c = std::cos(s.phi_rad), sn = std::sin(s.phi_rad), w2 = s.phi_rate_radps * s.phi_rate_radps;
      const double gravity = k.beta * robot.gravity_mps2 / robot.ball_radius_m;
      EXPECT_NEAR(k.alpha * theta_acc + (k.alpha + k.beta * c) * phi_acc - k.beta * sn * w2, tau, 1e-12 * tau)
          << s.phi_rad;
      EXPECT_NEAR((k.alpha + k.beta * c) * theta_acc + (k.alpha + k.gamma + 2 * k.beta * c) * phi_acc -
                      k.beta * sn * w2 - gravity * sn,
                  0.0, 1e-12 * (tau + gravity))
          << s.phi_rad;
    }
  }
}

TEST(Dynamics, LinearizedAndNonlinearAgreeForSmallLeans) {
  // Torque-free fall from half a degree: the models differ by terms of order phi^2.
  const RobotModel robot;
  const Plant nonlinear(robot, PlantOptions{false, false, 0.05});
  const Plant linear(robot, PlantOptions{true, false, 0.05});
  PlantState a{PlantAxis{0.0, 0.5 * M_PI / 180, 0.0, 0.0}, PlantAxis{}}, b = a;
  double worst = 0.0;
  for (int i = 0; i < 1500; ++i) {  // 0.3 s
    nonlinear.step(a, {0.0, 0.0}, 2e-4);
    linear.step(b, {0.0, 0.0}, 2e-4);
    worst = std::max(worst, std::abs(a[0].phi_rad - b[0].phi_rad));
  }
  const double lean = std::abs(a[0].phi_rad);
  EXPECT_GT(lean, 1.0 * M_PI / 180);  // it did fall a little
  EXPECT_LT(worst, 0.01 * lean);      // yet the models agree to ~phi^2
  EXPECT_GT(worst, 0.0);              // and they are different models
}

TEST(Dynamics, TorqueSaturates) {
  RobotModel robot;
  robot.max_torque_nm = 5.0;
  const Plant plant(robot, PlantOptions{false, false, 0.05});
  PlantState a{}, b{};
  plant.step(a, {5.0, 0.0}, 1e-3);
  plant.step(b, {500.0, 0.0}, 1e-3);
  EXPECT_DOUBLE_EQ(a[0].theta_rate_radps, b[0].theta_rate_radps);
}

TEST(Dynamics, ObservedStateRoundTrips) {
  const FlatConstants k = flat_constants(RobotModel{});
  const AxisState s{1.2, -0.3, 0.04, 0.1, 0.0};
  const AxisState back = observed_state(k, plant_from_state(k, s));
  EXPECT_NEAR(back.x_m, s.x_m, 1e-12);
  EXPECT_NEAR(back.v_mps, s.v_mps, 1e-12);
  EXPECT_NEAR(back.lean_rad, s.lean_rad, 1e-15);
  EXPECT_NEAR(back.lean_rate_radps, s.lean_rate_radps, 1e-15);
}

}  // namespace
}  // namespace flatnav
