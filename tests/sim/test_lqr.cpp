// The LQR balancer: its Riccati design checked against the equation itself and an independent
// scalar solution, its closed-loop poles, and the balancer in the nonlinear simulation.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "flatnav/primitives/keyframe.hpp"
#include "flatnav/primitives/stopping.hpp"
#include "flatnav/sim/controllers.hpp"
#include "flatnav/sim/dynamics.hpp"
#include "flatnav/sim/lqr.hpp"
#include "flatnav/sim/simulator.hpp"

namespace flatnav {
namespace {

constexpr double kRadPerDeg = M_PI / 180.0;
const RobotModel kRobot;
const FlatConstants kCmu = flat_constants(kRobot);

TEST(Lqr, TheDiscreteModelIsTheContinuousOneHeldOverAPeriod) {
  const double dt = 0.002;
  const AxisLinearModel c = continuous_axis_model(kRobot), d = discrete_axis_model(kRobot, dt);
  // The series of the zero-order hold, summed term by term: A_d = sum (A dt)^n / n!, B_d = sum A^n dt^(n+1) / (n+1)! B.
  Eigen::Matrix4d a_d = Eigen::Matrix4d::Zero(), term = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d b_sum = Eigen::Matrix4d::Zero();
  for (int n = 0; n < 25; ++n) {
    a_d += term;
    b_sum += term * dt / (n + 1);
    term = term * c.a * dt / (n + 1);
  }
  EXPECT_LT((d.a - a_d).norm(), 1e-12);
  EXPECT_LT((d.b - b_sum * c.b).norm(), 1e-12 * (b_sum * c.b).norm());
  // Upright is unstable: the open loop has a pole outside the unit circle (the inverted pendulum).
  EXPECT_GT(Eigen::EigenSolver<Eigen::Matrix4d>(d.a, false).eigenvalues().cwiseAbs().maxCoeff(), 1.0);
}

TEST(Lqr, TheLinearModelMatchesThePlantNearUpright) {
  // z' from the continuous model against the linearized plant's accelerations, moving, with the
  // viscous friction on (the Coulomb term is not linear and is left out of both).
  RobotModel robot = kRobot;
  robot.coulomb_friction_nm = 0.0;
  const AxisLinearModel c = continuous_axis_model(robot);
  const Plant plant(robot, {.linearized = true, .friction = true});
  const PlantAxis s{0.2, 0.01, 0.3, -0.2};
  const auto [theta_acc, phi_acc] = plant.accelerations(s, 2.0);
  const double r = kCmu.radius_m;
  const Eigen::Vector4d z(r * (s.theta_rad + s.phi_rad), r * (s.theta_rate_radps + s.phi_rate_radps), s.phi_rad,
                          s.phi_rate_radps);
  const Eigen::Vector4d dz = c.a * z + c.b * 2.0;
  EXPECT_NEAR(dz[0], z[1], 1e-12);
  EXPECT_NEAR(dz[1], r * (theta_acc + phi_acc), 1e-9);
  EXPECT_NEAR(dz[2], s.phi_rate_radps, 1e-12);
  EXPECT_NEAR(dz[3], phi_acc, 1e-9);
}

TEST(Lqr, TheRiccatiSolutionSatisfiesItsEquation) {
  const DareSolution design = lqr_design(kRobot);
  ASSERT_EQ(design.status, DareStatus::kConverged);
  const AxisLinearModel m = discrete_axis_model(kRobot, 1.0 / kRobot.control_rate_hz);
  const Eigen::Vector4d scales(kRobot.lqr_position_m, kRobot.lqr_velocity_mps, kRobot.lqr_lean_rad,
                               kRobot.lqr_lean_rate_radps);
  const Eigen::Matrix4d q = scales.cwiseInverse().cwiseAbs2().asDiagonal();
  const double r = 1.0 / (kRobot.lqr_torque_nm * kRobot.lqr_torque_nm);
  const Eigen::Matrix4d& p = design.p;
  const double s = r + m.b.dot(p * m.b);
  const Eigen::Matrix4d residual =
      m.a.transpose() * p * m.a - (m.a.transpose() * p * m.b) * (m.b.transpose() * p * m.a) / s + q - p;
  EXPECT_LT(residual.norm(), 1e-9 * p.norm());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(p).eigenvalues().minCoeff(), 0.0);
  EXPECT_LT(design.iterations, 60);
}

TEST(Lqr, TheClosedLoopPolesAreInsideTheUnitCircle) {
  const DareSolution design = lqr_design(kRobot);
  ASSERT_EQ(design.status, DareStatus::kConverged);
  const Eigen::Vector4d poles =
      closed_loop_pole_magnitudes(discrete_axis_model(kRobot, 1.0 / kRobot.control_rate_hz), design.k);
  EXPECT_LT(poles.maxCoeff(), 1.0);
}

TEST(Lqr, AScalarRiccatiEquationHasItsClosedForm) {
  // One state, embedded in the 4x4 solver as a decoupled block of stable unit-weight states.
  const double a = 1.05, b = 0.3, q = 2.0, r = 0.5;
  AxisLinearModel m;
  m.a = Eigen::Matrix4d::Identity() * 0.5;
  m.a(0, 0) = a;
  m.b = Eigen::Vector4d(b, 0.0, 0.0, 0.0);
  const DareSolution s = solve_dare(m, Eigen::Matrix4d::Identity() * q, r);
  ASSERT_EQ(s.status, DareStatus::kConverged);
  // p = q + a^2 p - a^2 b^2 p^2 / (r + b^2 p)  =>  b^2 p^2 + (r - a^2 r - q b^2) p - q r = 0.
  const double qa = b * b, qb = r - a * a * r - q * b * b, qc = -q * r;
  const double p = (-qb + std::sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
  EXPECT_NEAR(s.p(0, 0), p, 1e-10 * p);
  EXPECT_NEAR(s.k(0), a * b * p / (r + b * b * p), 1e-10);
  // The decoupled stable states: p = q / (1 - 0.25).
  EXPECT_NEAR(s.p(1, 1), q / 0.75, 1e-10);
}

TEST(Lqr, BadWeightsAreRefused) {
  const AxisLinearModel m = discrete_axis_model(kRobot, 0.002);
  EXPECT_EQ(solve_dare(m, Eigen::Matrix4d::Identity(), std::nan("")).status, DareStatus::kNotFinite);
  EXPECT_EQ(solve_dare(m, Eigen::Matrix4d::Identity(), -1.0).status, DareStatus::kNotFinite);
  RobotModel bad = kRobot;
  bad.lqr_lean_rad = -0.01;
  EXPECT_FALSE(bad.validate().valid());
  // An unstable mode the input cannot reach has no stabilizing solution.
  AxisLinearModel unreachable;
  unreachable.a = Eigen::Matrix4d::Identity() * 0.5;
  unreachable.a(0, 0) = 1.1;
  unreachable.b = Eigen::Vector4d(0.0, 1.0, 0.0, 0.0);
  EXPECT_EQ(solve_dare(unreachable, Eigen::Matrix4d::Identity(), 1.0).status, DareStatus::kNotConverged);
}

TEST(Controllers, TheLeanCommandIsCutBackToTheLimitAndSaysSo) {
  // A reference 1 m ahead at rest: the outer loop asks for far more lean than 5 degrees.
  Controller controller(ControllerKind::kCascaded, kRobot);
  const PlanarState at_rest{};
  const PlanarState ahead{AxisState{1.0, 0, 0, 0, 0}, AxisState{0.0, 0, 0, 0, 0}};
  EXPECT_TRUE(controller.update(at_rest, ahead, kRobot.lean_limit_rad, 0.002).lean_saturated);
  controller.reset();
  EXPECT_FALSE(controller.update(at_rest, ahead, 1.0, 0.002).lean_saturated);  // a 57 degree limit: not reached
}

TEST(Controllers, TheBalancerDoesNotWindUpWhileTheTorqueIsSaturated) {
  RobotModel weak = kRobot;
  weak.max_torque_nm = 1.0;
  Controller controller(ControllerKind::kFeedforward, weak);
  const PlanarState lean_ahead{AxisState{0, 0, 0.05, 0, 0}, AxisState{0, 0, 0, 0, 0}};
  const PlanarState lean_behind{AxisState{0, 0, -0.05, 0, 0}, AxisState{0, 0, 0, 0, 0}};
  const PlanarState upright{};
  ControlOutput out;
  for (int step = 0; step < 2500; ++step) out = controller.update(upright, lean_ahead, 1.0, 0.002);  // 5 s saturated
  ASSERT_TRUE(out.torque_saturated);
  EXPECT_LE(std::abs(out.torque_nm[0]), weak.max_torque_nm);
  // Wound up, the integral (5 s of the error) would outweigh the proportional term of the reversed error.
  const ControllerGains g = controller_gains(weak);
  ASSERT_GT(std::abs(g.lean_i * 0.05 * 5.0), 2.0 * std::abs(g.lean_p * 0.05));
  const double before = out.torque_nm[0];
  out = controller.update(upright, lean_behind, 1.0, 0.002);
  EXPECT_LT(before * out.torque_nm[0], 0.0) << "the reversed error reverses the torque at once";
}

TEST(Controllers, TorqueCommandingControllersStayWithinTheTorqueLimit) {
  RobotModel weak = kRobot;
  weak.max_torque_nm = 1.0;
  const PlanarState far{AxisState{2.0, 1.0, 0.1, 0, 0}, AxisState{0, 0, 0, 0, 0}};
  for (ControllerKind kind : {ControllerKind::kLqr, ControllerKind::kInverseDynamics}) {
    Controller controller(kind, weak);
    const ControlOutput out = controller.update(PlanarState{}, far, 1.0, 0.002);
    EXPECT_TRUE(out.torque_saturated);
    EXPECT_LE(std::abs(out.torque_nm[0]), 1.0);
  }
}

Reference rest_to_rest(double dx, double duration_s) {
  const KeyframeAxis start{0.0, 0.0, 0.0, 0.0, 0.0}, goal{dx, 0.0, 0.0, 0.0, 0.0};
  const PlanarSolution s =
      solve_planar(kCmu, planar_problem({0.0, {start, start}}, {duration_s, {goal, start}}), duration_s);
  return Reference::from_chain(Chain{{s.segment}, 0.0}, kCmu);
}

SimulationOptions lqr_options() {
  SimulationOptions o;
  o.controller = ControllerKind::kLqr;
  return o;
}

TEST(Lqr, TracksARestToRestTrajectory) {
  const SimulationResult r = simulate(kRobot, rest_to_rest(1.0, 4.0), lqr_options());
  EXPECT_FALSE(r.fell);
  EXPECT_LT(r.final_error_m, 0.01);
  EXPECT_LT(r.max_tracking_error_m, 0.03);
  EXPECT_LE(r.max_lean_over_plan_rad, 0.25 * kRadPerDeg);
}

TEST(Lqr, FollowsAPlanThatCreepsOnOneAxis) {
  // 2 m along y while x creeps 4 cm (mm/s): there the Coulomb friction's steep smoothed sign holds
  // the ball back unless it is compensated at the ball's measured speed (it lagged by centimetres).
  const KeyframeAxis rest{0.0, 0.0, 0.0, 0.0, 0.0};
  const KeyframeAxis crept{0.04, 0.0, 0.0, 0.0, 0.0}, moved{2.0, 0.0, 0.0, 0.0, 0.0};
  const PlanarSolution s = solve_planar(kCmu, planar_problem({0.0, {rest, rest}}, {12.0, {crept, moved}}), 12.0);
  ASSERT_EQ(s.status, SolveStatus::kOk);
  const SimulationResult r = simulate(kRobot, Reference::from_chain(Chain{{s.segment}, 0.0}, kCmu), lqr_options());
  EXPECT_FALSE(r.fell);
  EXPECT_LT(r.max_tracking_error_m, 0.002);
  EXPECT_LT(r.final_error_m, 0.002);
}

TEST(Lqr, TracksARecoveryTrajectoryFromAMovingLeaningStart) {
  // The stop from 0.6 m/s with a 3 degree lean, tracked from that state.
  const AxisState x{0.0, 0.6, 3 * kRadPerDeg, 0.0, 0.0}, y{0.0, 0.0, 0.0, 0.0, 0.0};
  const StoppingTrajectory stop =
      stopping_trajectory(kCmu, PlanarState{x, y}, kRobot.lean_limit_rad, kRobot.emergency_lean_limit_rad);
  ASSERT_EQ(stop.status, SolveStatus::kOk);
  const SimulationResult r = simulate(kRobot, Reference::from_chain(Chain{{stop.segment}, 0.0}, kCmu), lqr_options());
  EXPECT_FALSE(r.fell);
  EXPECT_LT(r.max_tracking_error_m, 0.03);
  EXPECT_LT(std::hypot(r.log.back().x.v_mps, r.log.back().y.v_mps), 0.02);
}

TEST(Lqr, SurvivesTheOneMetrePerSecondPushTheCascadedControllerSurvives) {
  for (ControllerKind kind : {ControllerKind::kCascaded, ControllerKind::kLqr}) {
    SimulationOptions o;
    o.controller = kind;
    o.pushes = {{0.5, 1.0, 0.0}};
    o.recover = true;
    o.settle_s = 6.0;
    const SimulationResult r = simulate(kRobot, rest_to_rest(0.0, 1.0), o);
    EXPECT_FALSE(r.fell) << static_cast<int>(kind);
    EXPECT_GE(r.recoveries, 1);
    EXPECT_LT(std::hypot(r.log.back().x.v_mps, r.log.back().y.v_mps), 0.05) << static_cast<int>(kind);
  }
}

}  // namespace
}  // namespace flatnav
