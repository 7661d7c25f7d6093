#include <gtest/gtest.h>

#include <cmath>

#include "../test_support.hpp"
#include "flatnav/primitives/time_scaling.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav {
namespace {

using test::cmu;
constexpr double kDeg = M_PI / 180.0;

double dense_max_lean(const PlanarSegment& p, double g) {
  double best = 0.0;
  for (int i = 0; i <= 20000; ++i) {
    const double t = p.duration_s() * i / 20000.0;
    best = std::max(best, std::hypot(p.x.derivative(t, 2), p.y.derivative(t, 2)) / g);
  }
  return best;
}

PlanarProblem rest_problem(double dx, double dy) {
  return planar_problem(test::rest_keyframe(0, 0, 0), test::rest_keyframe(1, dx, dy));
}

PlanarProblem moving_problem(double vx, double vy, double lean_y) {
  // Start moving and leaning; stop anywhere (final position free).
  Keyframe from{0.0, {KeyframeAxis{0.0, vx, 0.0, 0.0, 0.0}, KeyframeAxis{0.0, vy, lean_y, 0.0, 0.0}}};
  Keyframe to{1.0, {KeyframeAxis{std::nullopt, 0.0, 0.0, 0.0, 0.0}, KeyframeAxis{std::nullopt, 0.0, 0.0, 0.0, 0.0}}};
  return planar_problem(from, to);
}

TEST(TimeScaling, MaxCombinedLeanMatchesDenseSampling) {
  const FlatConstants k = cmu();
  const PlanarSolution sol = solve_planar(k, moving_problem(0.9, -0.4, 0.03), 2.0);
  ASSERT_EQ(sol.status, SolveStatus::kOk);
  const double dense = dense_max_lean(sol.segment, k.gravity_mps2);
  EXPECT_NEAR(max_combined_lean_rad(sol.segment, k.gravity_mps2), dense, 1e-6 * dense);
}

TEST(TimeScaling, RestToRestStretchIsTheClosedForm) {
  // Rest to rest, S = S0 + dS p(t/T) with the nonic smoothstep p; the lean is |dS| |p''| / (g T^2),
  // so the shortest duration is sqrt(|dS| max|p''| / (g limit)).
  const FlatConstants k = cmu();
  double max_p2 = 0.0;
  for (int i = 0; i <= 100000; ++i) {
    const double s = i / 100000.0;
    const double p2 = 2520 * std::pow(s, 3) - 12600 * std::pow(s, 4) + 22680 * std::pow(s, 5) - 17640 * std::pow(s, 6) +
                      5040 * std::pow(s, 7);
    max_p2 = std::max(max_p2, std::abs(p2));
  }
  const double dx = 2.0, dy = 1.0, limit = 5 * kDeg;
  const double delta_s = k.lambda1 * std::hypot(dx, dy) / k.radius_m;
  const double expected = std::sqrt(delta_s * max_p2 / (k.gravity_mps2 * limit));
  const PlanarProblem problem = rest_problem(dx, dy);
  ASSERT_TRUE(is_rest_to_rest(problem));
  const StretchResult r = stretch_to_lean_limit(k, problem, 3.0, limit);
  ASSERT_EQ(r.status, SolveStatus::kOk);
  EXPECT_NEAR(r.segment.duration_s(), expected, 1e-6 * expected);
  EXPECT_NEAR(r.stretch_factor, expected / 3.0, 1e-6);
  EXPECT_NEAR(dense_max_lean(r.segment, k.gravity_mps2), limit, 1e-5 * limit);
}

TEST(TimeScaling, RestToRestRetimingIsExact) {
  // The same unit-time polynomial solves the rest-to-rest problem at every duration.
  const FlatConstants k = cmu();
  const PlanarProblem problem = rest_problem(1.5, -0.5);
  const PlanarSolution a = solve_planar(k, problem, 2.0);
  const PlanarSolution b = solve_planar(k, problem, 5.0);
  ASSERT_EQ(a.status, SolveStatus::kOk);
  ASSERT_EQ(b.status, SolveStatus::kOk);
  const PlanarSegment stretched = retimed(a.segment, 5.0);
  for (double t = 0; t <= 5.0; t += 0.5) {
    for (int order = 0; order < 5; ++order) {
      EXPECT_NEAR(stretched.x.derivative(t, order), b.segment.x.derivative(t, order), 1e-9);
      EXPECT_NEAR(stretched.y.derivative(t, order), b.segment.y.derivative(t, order), 1e-9);
    }
  }
}

TEST(TimeScaling, SearchAgreesWithTheClosedFormWithinOnePercent) {
  const FlatConstants k = cmu();
  const PlanarProblem problem = rest_problem(2.0, 1.0);
  const StretchResult exact = stretch_to_lean_limit(k, problem, 3.0, 5 * kDeg);
  const StretchResult searched = stretch_by_search(k, problem, 3.0, 5 * kDeg);
  ASSERT_EQ(searched.status, SolveStatus::kOk);
  EXPECT_GE(searched.segment.duration_s(), exact.segment.duration_s() * (1 - 1e-9));
  EXPECT_LE(searched.segment.duration_s(), exact.segment.duration_s() * 1.01);
}

TEST(TimeScaling, GeneralStretchIsTightToOnePercentAndKeepsBoundaryValues) {
  const FlatConstants k = cmu();
  const double limit = 5 * kDeg;
  const PlanarProblem problem = moving_problem(1.0, 0.5, 0.035);
  const StretchResult r = stretch_to_lean_limit(k, problem, 1.5, limit);
  ASSERT_EQ(r.status, SolveStatus::kOk);
  EXPECT_GT(r.stretch_factor, 1.0);
  EXPECT_LE(dense_max_lean(r.segment, k.gravity_mps2), limit * (1 + 1e-6));
  // 1% shorter, re-solved with the same physical boundary values, breaks the limit.
  const PlanarSolution shorter = solve_planar(k, problem, r.segment.duration_s() / 1.01);
  ASSERT_EQ(shorter.status, SolveStatus::kOk);
  EXPECT_GT(dense_max_lean(shorter.segment, k.gravity_mps2), limit);
  // The physical initial state is kept, not scaled.
  const AxisState x0 = from_flat(k, r.segment.x.jet(0.0));
  const AxisState y0 = from_flat(k, r.segment.y.jet(0.0));
  EXPECT_NEAR(x0.v_mps, 1.0, 1e-9);
  EXPECT_NEAR(y0.v_mps, 0.5, 1e-9);
  EXPECT_NEAR(y0.lean_rad, 0.035, 1e-12);
  const AxisState x1 = from_flat(k, r.segment.x.jet(r.segment.duration_s()));
  EXPECT_NEAR(x1.v_mps, 0.0, 1e-9);
}

TEST(TimeScaling, NoStretchWhenAlreadyWithinTheLimit) {
  const FlatConstants k = cmu();
  const StretchResult r = stretch_to_lean_limit(k, rest_problem(0.5, 0.0), 6.0, 5 * kDeg);
  ASSERT_EQ(r.status, SolveStatus::kOk);
  EXPECT_EQ(r.stretch_factor, 1.0);
  EXPECT_EQ(r.segment.duration_s(), 6.0);
}

TEST(TimeScaling, AnInitialLeanAboveTheLimitCannotBeMet) {
  const FlatConstants k = cmu();
  const StretchResult r = stretch_to_lean_limit(k, moving_problem(0.0, 0.0, 6 * kDeg), 3.0, 5 * kDeg);
  EXPECT_EQ(r.status, SolveStatus::kLeanLimitUnreachable);
}

TEST(TimeScaling, SolverFailuresPassThrough) {
  const FlatConstants k = cmu();
  PlanarProblem underdetermined;
  underdetermined.x.add(at_start(Quantity::kPosition, 0.0));
  underdetermined.y = underdetermined.x;
  EXPECT_EQ(stretch_to_lean_limit(k, underdetermined, 2.0, 0.1).status, SolveStatus::kUnderdetermined);
  EXPECT_EQ(stretch_to_lean_limit(k, rest_problem(1, 0), 2.0, -0.1).status, SolveStatus::kInvalidInput);
  EXPECT_EQ(stretch_to_lean_limit(k, rest_problem(1, 0), 2.0, NAN).status, SolveStatus::kInvalidInput);
}

double dense_max_speed(const FlatConstants& k, const PlanarSegment& p) {
  double best = 0.0;
  for (int i = 0; i <= 20000; ++i) {
    const double t = p.duration_s() * i / 20000.0;
    const PlanarState s = segment_state(k, p, t);
    best = std::max(best, std::hypot(s.x.v_mps, s.y.v_mps));
  }
  return best;
}

TEST(TimeScaling, StretchToLimitsKeepsBothLimitsAndIsTheShortest) {
  const FlatConstants k = cmu();
  const double lean_limit = 5 * kDeg, speed_limit = 1.0;
  // Rest to rest (retimed exactly) and from a moving start (re-solved per candidate).
  for (const PlanarProblem& problem :
       {rest_problem(2.0, 0.5), rest_problem(0.0, 4.0), moving_problem(0.9, -0.4, 0.03)}) {
    const StretchResult r = stretch_to_limits(k, problem, 1.0, lean_limit, speed_limit);
    ASSERT_EQ(r.status, SolveStatus::kOk);
    EXPECT_LE(dense_max_lean(r.segment, k.gravity_mps2), lean_limit * (1 + 1e-9));
    EXPECT_LE(dense_max_speed(k, r.segment), speed_limit * (1 + 1e-6));
    EXPECT_NEAR(r.max_lean_rad, dense_max_lean(r.segment, k.gravity_mps2), 1e-6);
    // The same problem 1% faster passes a limit: the stretch is the shortest within its bracket.
    const PlanarSolution faster = solve_planar(k, problem, 0.99 * r.segment.duration_s());
    ASSERT_EQ(faster.status, SolveStatus::kOk);
    EXPECT_TRUE(dense_max_speed(k, faster.segment) > speed_limit ||
                dense_max_lean(faster.segment, k.gravity_mps2) > lean_limit);
    // Its boundary values are the problem's: the re-solve at its duration is the same segment.
    const PlanarSolution again = solve_planar(k, problem, r.segment.duration_s());
    for (int i = 0; i < kNumCoefficients; ++i) {
      EXPECT_NEAR(again.segment.x.coefficients[i], r.segment.x.coefficients[i],
                  1e-9 * (1 + std::abs(again.segment.x.coefficients[i])));
      EXPECT_NEAR(again.segment.y.coefficients[i], r.segment.y.coefficients[i],
                  1e-9 * (1 + std::abs(again.segment.y.coefficients[i])));
    }
  }
}

TEST(TimeScaling, StretchToLimitsOnlyLeanBindsIsTheLeanStretch) {
  const FlatConstants k = cmu();
  const PlanarProblem problem = rest_problem(0.5, 0.0);
  const StretchResult lean = stretch_to_lean_limit(k, problem, 1.0, 5 * kDeg);
  const StretchResult both = stretch_to_limits(k, problem, 1.0, 5 * kDeg, 1.0);
  ASSERT_EQ(both.status, SolveStatus::kOk);
  EXPECT_EQ(both.segment.duration_s(), lean.segment.duration_s());
  EXPECT_EQ(stretch_to_limits(k, problem, 1.0, 5 * kDeg, 0.0).status, SolveStatus::kInvalidInput);
  EXPECT_EQ(stretch_to_limits(k, problem, 1.0, 5 * kDeg, std::nan("")).status, SolveStatus::kInvalidInput);
}

}  // namespace
}  // namespace flatnav
