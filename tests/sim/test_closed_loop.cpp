#include <gtest/gtest.h>

#include <limits>

#include <cmath>

#include "flatnav/primitives/auto_timing.hpp"
#include "flatnav/primitives/keyframe.hpp"
#include "flatnav/primitives/stopping.hpp"
#include "flatnav/sim/simulator.hpp"

namespace flatnav {
namespace {

constexpr double kDeg = M_PI / 180.0;
const RobotModel kRobot;
const FlatConstants kCmu = flat_constants(kRobot);

Reference rest_to_rest(double dx, double duration_s) {
  const KeyframeAxis start{0.0, 0.0, 0.0, 0.0, 0.0}, goal{dx, 0.0, 0.0, 0.0, 0.0};
  const PlanarSolution s =
      solve_planar(kCmu, planar_problem({0.0, {start, start}}, {duration_s, {goal, start}}), duration_s);
  return Reference::from_chain(Chain{{s.segment}, 0.0}, kCmu);
}

double final_speed(const SimulationResult& r) { return std::hypot(r.log.back().x.v_mps, r.log.back().y.v_mps); }

TEST(ClosedLoop, CascadedRestToRestEndsAtTheGoalWithinTheLimit) {
  // The paper's Fig. 6(a): 1 m in 4 s.
  const SimulationResult r = simulate(kRobot, rest_to_rest(1.0, 4.0), {});
  EXPECT_FALSE(r.fell);
  EXPECT_LT(r.final_error_m, 0.02);
  EXPECT_LE(r.max_lean_rad, kRobot.lean_limit_rad + 1 * kDeg);
  EXPECT_LT(final_speed(r), 0.02);
}

/// A chain at the lean limit through a turn: 6 m east, then 4 m north, timed within 5 degrees and 1 m/s.
Reference lean_limited_turn() {
  auto at = [](double x, double y, bool rest) {
    Keyframe k{0.0,
               {KeyframeAxis{x, std::nullopt, std::nullopt, std::nullopt, std::nullopt},
                KeyframeAxis{y, std::nullopt, std::nullopt, std::nullopt, std::nullopt}}};
    if (rest)
      for (auto& a : k.axes) a = {a.x_m, 0.0, 0.0, 0.0, 0.0};
    return k;
  };
  const std::vector<Keyframe> keyframes{at(0, 0, true), at(3, 0, false), at(6, 0, false), at(6, 2, false),
                                        at(6, 4, true)};
  const AutoTimingResult timed =
      auto_time_chain(kCmu, keyframes, auto_timing_within({kRobot.lean_limit_rad, kRobot.speed_limit_mps}));
  EXPECT_EQ(timed.status, SolveStatus::kOk);
  return Reference::from_chain(timed.chain, kCmu);
}

TEST(ClosedLoop, WithTheTorqueFeedForwardTheExecutedLeanFollowsThePlans) {
  const Reference plan = lean_limited_turn();
  double planned_lean_rad = 0.0;
  for (double t = plan.start_time_s(); t <= plan.end_time_s(); t += 0.002) {
    const PlanarState r = plan.at(t);
    planned_lean_rad = std::max(planned_lean_rad, std::hypot(r.x.lean_rad, r.y.lean_rad));
  }
  const SimulationResult with = simulate(kRobot, plan, {});
  EXPECT_FALSE(with.fell);
  EXPECT_LE(with.max_lean_rad, planned_lean_rad + 0.25 * kDeg);
  EXPECT_LT(with.max_tracking_error_m, 0.03);
  // The knob does what it says: the lean PID alone lags the plan, and leans further to catch up.
  RobotModel pid_only = kRobot;
  pid_only.torque_feedforward = 0.0;
  const SimulationResult without = simulate(pid_only, plan, {});
  EXPECT_GT(without.max_tracking_error_m, 2.0 * with.max_tracking_error_m);
}

TEST(ClosedLoop, InverseDynamicsTracksTheSameTrajectory) {
  SimulationOptions o;
  o.controller = ControllerKind::kInverseDynamics;
  const SimulationResult r = simulate(kRobot, rest_to_rest(1.0, 4.0), o);
  EXPECT_FALSE(r.fell);
  EXPECT_LT(r.final_error_m, 0.02);
  EXPECT_LT(r.max_tracking_error_m, 0.05);
}

TEST(ClosedLoop, FeedforwardAloneMissesTheGoalThatFeedbackReaches) {
  SimulationOptions ff;
  ff.controller = ControllerKind::kFeedforward;
  const SimulationResult open = simulate(kRobot, rest_to_rest(1.0, 4.0), ff);
  const SimulationResult closed = simulate(kRobot, rest_to_rest(1.0, 4.0), {});
  EXPECT_FALSE(open.fell);
  EXPECT_GT(open.final_error_m, 0.03);  // no position feedback: the lean alone does not land it
  EXPECT_GT(open.final_error_m, 3 * closed.final_error_m);
}

TEST(ClosedLoop, RecoversFromATwoDegreeLean) {
  SimulationOptions o;
  o.initial_lean_rad = std::array<double, 2>{2 * kDeg, 0.0};
  o.recover = true;
  const SimulationResult r = simulate(kRobot, rest_to_rest(0.0, 1.0), o);
  EXPECT_FALSE(r.fell);
  EXPECT_GE(r.recoveries, 1);
  EXPECT_LT(final_speed(r), 0.05);
  EXPECT_LT(std::abs(r.log.back().x.lean_rad), 0.5 * kDeg);
}

TEST(ClosedLoop, RecoversFromAOneMetrePerSecondPush) {
  SimulationOptions o;
  o.pushes = {{0.5, 1.0, 0.0}};
  o.recover = true;
  o.settle_s = 6.0;
  const SimulationResult r = simulate(kRobot, rest_to_rest(0.0, 1.0), o);
  EXPECT_FALSE(r.fell);
  EXPECT_GE(r.recoveries, 1);
  EXPECT_LT(final_speed(r), 0.05);
  // The push really happened: right after it the ball moved at about 1 m/s.
  double peak = 0.0;
  for (const LogRow& row : r.log) peak = std::max(peak, row.x.v_mps);
  EXPECT_GT(peak, 0.8);
}

TEST(ClosedLoop, NoiseIsSeededAndDelayIsTolerated) {
  SimulationOptions o;
  o.imu_noise_rad = 0.002;
  o.control_delay_steps = 1;
  o.seed = 4;
  const SimulationResult a = simulate(kRobot, rest_to_rest(1.0, 4.0), o);
  const SimulationResult b = simulate(kRobot, rest_to_rest(1.0, 4.0), o);
  o.seed = 5;
  const SimulationResult c = simulate(kRobot, rest_to_rest(1.0, 4.0), o);
  ASSERT_EQ(a.log.size(), b.log.size());
  EXPECT_EQ(a.log.back().x.x_m, b.log.back().x.x_m);
  EXPECT_NE(a.log.back().x.x_m, c.log.back().x.x_m);
  EXPECT_FALSE(a.fell);
  EXPECT_LT(a.final_error_m, 0.05);
}

TEST(Recovery, StoppingTrajectoryStartsAtTheStateAndStopsWithinTheLimit) {
  const AxisState x{0.3, 0.8, 0.01, 0.02, 0.0}, y{-0.1, -0.4, 0.02, 0.0, 0.0};
  const StoppingTrajectory stop = stopping_trajectory(kCmu, PlanarState{x, y}, 5 * kDeg, 10 * kDeg);
  ASSERT_EQ(stop.status, SolveStatus::kOk);
  EXPECT_FALSE(stop.emergency);
  const AxisState x0 = from_flat(kCmu, stop.segment.x.jet(0.0));
  EXPECT_NEAR(x0.x_m, 0.3, 1e-9);
  EXPECT_NEAR(x0.v_mps, 0.8, 1e-9);
  const AxisState end = from_flat(kCmu, stop.segment.x.jet(stop.segment.duration_s()));
  EXPECT_NEAR(end.v_mps, 0.0, 1e-9);
  EXPECT_LE(max_combined_lean_rad(stop.segment, kCmu.gravity_mps2), 5 * kDeg * (1 + 1e-9));
}

TEST(Recovery, FallsBackToTheEmergencyLimitAndReportsTheImpossible) {
  const AxisState leaning{0.0, 0.0, 7 * kDeg, 0.0, 0.0}, still{};
  const StoppingTrajectory emergency = stopping_trajectory(kCmu, PlanarState{leaning, still}, 5 * kDeg, 10 * kDeg);
  ASSERT_EQ(emergency.status, SolveStatus::kOk);
  EXPECT_TRUE(emergency.emergency);
  EXPECT_LE(max_combined_lean_rad(emergency.segment, kCmu.gravity_mps2), 10 * kDeg * (1 + 1e-9));
  const AxisState fallen{0.0, 0.0, 12 * kDeg, 0.0, 0.0};
  EXPECT_EQ(stopping_trajectory(kCmu, PlanarState{fallen, still}, 5 * kDeg, 10 * kDeg).status,
            SolveStatus::kLeanLimitUnreachable);
}

}  // namespace
}  // namespace flatnav

namespace flatnav {
namespace {

TEST(Disturbance, EachThresholdAloneTriggersAndAVelocityErrorNeedsDrift) {
  const PlanarState ref{AxisState{1.0, 0.5, 0.01, 0, 0}, AxisState{2.0, 0.0, 0.0, 0, 0}};
  const DisturbanceThresholds t{
      .position_error_m = 0.15, .velocity_error_mps = 0.4, .drift_m = 0.05, .lean_error_rad = 0.05};
  PlanarState m{ref[0], ref[1]};
  EXPECT_FALSE(disturbed(ref, m, t));
  m.y.x_m = 2.16;
  EXPECT_TRUE(disturbed(ref, m, t));
  m.y.x_m = 2.0, m.x.lean_rad = 0.07;
  EXPECT_TRUE(disturbed(ref, m, t));
  m.x.lean_rad = 0.01, m.x.v_mps = 1.0;  // 0.5 m/s off, but on the spot: a lag, not a push
  EXPECT_FALSE(disturbed(ref, m, t));
  m.x.x_m = 1.06;  // ... and drifting
  EXPECT_TRUE(disturbed(ref, m, t));
}

/// `steps` control steps whose velocity error alternates +-jitter_mps along x, from t_s.
void jitter(DisturbanceDetector& detector, double jitter_mps, int steps, double t_s = 0.0) {
  const PlanarState ref{AxisState{1.0, 0.5, 0, 0, 0}, AxisState{2.0, 0.0, 0, 0, 0}};
  for (int i = 0; i < steps; ++i) {
    PlanarState m = ref;
    m.x.v_mps += i % 2 == 0 ? jitter_mps : -jitter_mps;
    EXPECT_FALSE(detector.disturbed(ref, m, t_s + 0.002 * i)) << i;
  }
}

/// A detector with the navigator's settings after 4 s of +-jitter_mps.
DisturbanceDetector after_jitter(double jitter_mps, int steps) {
  DisturbanceDetector detector({.velocity_error_mps = 0.2, .velocity_noise_sigmas = 4.0, .noise_time_s = 1.0});
  jitter(detector, jitter_mps, steps);
  return detector;
}

/// When an exact sensor's detector notices a push that accelerates the robot off its plan at
/// `rate_mps2` (velocity error a t, drift a t^2 / 2), s after it begins; never: infinity.
double noticed_after_s(double rate_mps2) {
  DisturbanceDetector detector = after_jitter(0.002, 2000);
  const PlanarState ref{AxisState{1.0, 0.5, 0, 0, 0}, AxisState{2.0, 0.0, 0, 0, 0}};
  for (int i = 0; i < 1000; ++i) {
    const double t_s = 0.002 * i;
    PlanarState m = ref;
    m.y.v_mps = rate_mps2 * t_s;
    m.y.x_m += 0.5 * rate_mps2 * t_s * t_s;
    if (detector.disturbed(ref, m, 4.0 + t_s)) return t_s;
  }
  return std::numeric_limits<double>::infinity();
}

TEST(Disturbance, TheVelocityThresholdRisesAboveANoisySensorsJitterAndOnlyThen) {
  const PlanarState ref{AxisState{1.0, 0.5, 0, 0, 0}, AxisState{2.0, 0.0, 0, 0, 0}};
  PlanarState pushed = ref;
  // An exact sensor: the floor stays far under the fixed threshold, and 0.21 m/s is a push.
  DisturbanceDetector exact = after_jitter(0.002, 2000);
  EXPECT_DOUBLE_EQ(exact.velocity_threshold_mps(), 0.2);
  pushed.y.v_mps = 0.21;
  EXPECT_TRUE(exact.disturbed(ref, pushed, 4.0));
  // Jitter of 0.08 m/s for 4 s (four time constants): the threshold is 4 RMS of the running mean
  // square, a first-order filter from zero: its 1999 updates (the first step has no interval) of
  // weight dt / tau each leave 0.08^2 (1 - (1 - dt / tau)^1999).
  DisturbanceDetector noisy = after_jitter(0.08, 2000);
  const double w = 0.002 / 1.0;
  const double mean_square = 0.08 * 0.08 * (1.0 - std::pow(1.0 - w, 1999));
  EXPECT_NEAR(noisy.velocity_threshold_mps(), 4.0 * std::sqrt(mean_square), 1e-12);
  pushed.y.v_mps = 0.28;
  EXPECT_FALSE(noisy.disturbed(ref, pushed, 4.0));
  pushed.y.v_mps = 0.35;
  EXPECT_TRUE(noisy.disturbed(ref, pushed, 4.002));
  // A push is not counted into the floor: noticed, it leaves the threshold as it was.
  const double before = noisy.velocity_threshold_mps();
  pushed.y.v_mps = 1.0;
  EXPECT_TRUE(noisy.disturbed(ref, pushed, 4.004));
  EXPECT_DOUBLE_EQ(noisy.velocity_threshold_mps(), before);
  // The floor follows the jitter (2000 more updates toward 0.15^2), but never rises above its cap
  // (1 m/s), however much the sensor jitters.
  jitter(noisy, 0.15, 2000, 4.006);
  const double with_028 = mean_square + w * (0.28 * 0.28 - mean_square);  // the one undisturbed step above
  const double after = 0.15 * 0.15 + (with_028 - 0.15 * 0.15) * std::pow(1.0 - w, 2000);
  EXPECT_NEAR(noisy.velocity_threshold_mps(), 4.0 * std::sqrt(after), 1e-12);
  jitter(noisy, 0.3, 2000, 8.008);
  EXPECT_DOUBLE_EQ(noisy.velocity_threshold_mps(), 1.0);
}

TEST(Disturbance, AnErrorGrowingOverTenthsOfASecondIsNoticedByItsDrift) {
  // Every undisturbed step feeds the floor, so an error growing slower than about 5 m/s^2 raises
  // its own velocity threshold as it grows (4 RMS of a ramp keeps ahead of it after 0.19 s): a push
  // that builds up over tenths of a second is noticed by its drift, at 0.15 m.
  // Each is noticed at the first control step (2 ms) after its error passes the threshold.
  const auto within_a_step_after = [](double t_s, double crossing_s) {
    return t_s > crossing_s - 1e-9 && t_s <= crossing_s + 0.002 + 1e-9;
  };
  EXPECT_TRUE(within_a_step_after(noticed_after_s(10.0), 0.2 / 10.0));  // sudden: by its velocity, at 0.2 m/s
  EXPECT_TRUE(within_a_step_after(noticed_after_s(1.0), std::sqrt(2 * 0.15 / 1.0)));  // by its drift, at 0.15 m
  EXPECT_TRUE(within_a_step_after(noticed_after_s(0.5), std::sqrt(2 * 0.15 / 0.5)));
}

}  // namespace
}  // namespace flatnav

namespace flatnav {
namespace {

TEST(Simulation, APushNowActsAsTheSameScheduledPush) {
  // A node's push topic pushes the running simulation; it must do what a push in the options does.
  const Robot robot(kRobot);
  const PlanarState rest{AxisState{1.0, 0, 0, 0, 0}, AxisState{2.0, 0, 0, 0, 0}};
  SimulationOptions scheduled;
  scheduled.pushes = {Push{0.1, 0.3, -0.2}};
  Simulation a(robot, rest, 0.0, scheduled), b(robot, rest, 0.0, SimulationOptions{});
  const double limit = robot.limits().command_lean_rad();
  for (int i = 0; i < 500; ++i) {
    if (std::abs(b.time_s() - 0.1) < 1e-9) {
      b.push_now(0.3, -0.2);
      EXPECT_NEAR(b.measured().x.v_mps, a.measured().x.v_mps, 1e-12);
      EXPECT_NEAR(b.measured().y.v_mps, a.measured().y.v_mps, 1e-12);
      b.push_now(std::nan(""), 1.0);  // ignored
    }
    a.step(rest, limit, false), b.step(rest, limit, false);
  }
  EXPECT_GT(std::abs(a.true_state().x.x_m - 1.0), 1e-3);  // the push moved it
  EXPECT_NEAR(b.true_state().x.x_m, a.true_state().x.x_m, 1e-12);
  EXPECT_NEAR(b.true_state().y.x_m, a.true_state().y.x_m, 1e-12);
  EXPECT_NEAR(b.true_state().x.lean_rad, a.true_state().x.lean_rad, 1e-12);
}

TEST(Simulation, ARunThatLeavesTheModelsRangeIsReportedDivergedWithUnboundedMaxima) {
  const PlanarState rest{AxisState{1.0, 0, 0, 0, 0}, AxisState{2.0, 0, 0, 0, 0}};
  // A control rate far too low for the plant: the lean runs away past horizontal, finite but
  // meaningless.
  RobotModel slow = kRobot;
  slow.control_rate_hz = 1.0;
  const Robot slow_robot(slow);
  PlanarState leaning = rest;
  leaning.x.lean_rad = 0.05;
  Simulation a(slow_robot, leaning, 0.0, SimulationOptions{});
  // Twenty control steps held at rest, or until the robot falls.
  const auto hold = [&](Simulation& sim, const Robot& r) {
    for (int i = 0; i < 20 && !sim.fell(); ++i) sim.step(rest, r.limits().command_lean_rad(), false);
  };
  hold(a, slow_robot);
  ASSERT_TRUE(a.fell());
  EXPECT_TRUE(a.result().diverged);
  EXPECT_TRUE(std::isinf(a.result().max_lean_rad));
  // A sensor whose noise is not finite at once: diverged at the first step, and no maximum is 0.
  const Robot robot(kRobot);
  SimulationOptions noisy;
  noisy.imu_noise_rad = 1e308;
  Simulation b(robot, rest, 0.0, noisy);
  hold(b, robot);
  ASSERT_TRUE(b.fell());
  EXPECT_TRUE(b.result().diverged);
  EXPECT_TRUE(std::isinf(b.result().max_lean_rad));
  EXPECT_TRUE(std::isinf(b.result().max_tracking_error_m));
  // A robot that only tips over (past 20 degrees, not past horizontal) fell without diverging.
  PlanarState tipped_state = rest;
  tipped_state.x.lean_rad = 0.3;
  SimulationOptions tipped;
  tipped.fall_lean_rad = 0.2;
  Simulation c(robot, tipped_state, 0.0, tipped);
  hold(c, robot);
  ASSERT_TRUE(c.fell());
  EXPECT_FALSE(c.result().diverged);
  EXPECT_TRUE(std::isfinite(c.result().max_lean_rad));
}

}  // namespace
}  // namespace flatnav
