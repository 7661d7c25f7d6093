#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../test_support.hpp"
#include "flatnav/primitives/segment_qp.hpp"

namespace flatnav {
namespace {

using test::cmu;

/// The nonic smoothstep: the unique rest-to-rest nonic from 0 to 1 (all derivatives 1..4 zero at both ends).
double smoothstep9(double s) {
  return s * s * s * s * s * (126 - 420 * s + 540 * s * s - 315 * s * s * s + 70 * s * s * s * s);
}

AxisProblem rest_to_rest(double x0, double x1) {
  AxisProblem p;
  for (Quantity q :
       {Quantity::kPosition, Quantity::kVelocity, Quantity::kLean, Quantity::kLeanRate, Quantity::kLeanAccel}) {
    p.add(at_start(q, q == Quantity::kPosition ? x0 : 0.0));
    p.add(at_end(q, q == Quantity::kPosition ? x1 : 0.0));
  }
  return p;
}

AxisProblem recovery(double v0, double lean0) {
  AxisProblem p;
  p.add(at_start(Quantity::kPosition, 0.0));
  p.add(at_start(Quantity::kVelocity, v0));
  p.add(at_start(Quantity::kLean, lean0));
  p.add(at_start(Quantity::kLeanRate, 0.0));
  p.add(at_start(Quantity::kLeanAccel, 0.0));
  for (Quantity q : {Quantity::kVelocity, Quantity::kLean, Quantity::kLeanRate, Quantity::kLeanAccel}) {
    p.add(at_end(q, 0.0));
  }
  return p;
}

void expect_conditions_met(const FlatConstants& k, const AxisProblem& p, const Segment& seg, double tol) {
  for (const Condition& c : p) {
    const FlatJet jet = seg.jet(c.s * seg.duration_s);
    double value = 0.0;
    if (c.general) {
      for (int j = 0; j < 5; ++j) value += c.weights[j] * jet[j];
    } else {
      value = evaluate(k, c.quantity, jet);
    }
    EXPECT_NEAR(value, c.value, tol * (1 + std::abs(c.value))) << "condition at s=" << c.s;
  }
}

TEST(SegmentQp, RestToRestIsTheNonicSmoothstepInTheFlatOutput) {
  const FlatConstants k = cmu();
  const SegmentSolution sol = solve_segment(k, rest_to_rest(0.0, 2.0), 3.0);
  ASSERT_EQ(sol.status, SolveStatus::kOk);
  // At rest S = lambda1 x / r (S'' = 0), so S(t) = (lambda1 * 2 / r) * smoothstep(t / 3).
  const double delta_s = k.lambda1 * 2.0 / k.radius_m;
  for (double t = 0.0; t <= 3.0; t += 0.25) {
    EXPECT_NEAR(sol.segment.derivative(t, 0), delta_s * smoothstep9(t / 3.0), 1e-9 * delta_s);
  }
}

TEST(SegmentQp, EveryFixedConditionIsMet) {
  const FlatConstants k = cmu();
  for (const AxisProblem& p : {rest_to_rest(-1.0, 2.5), recovery(0.9, 0.03)}) {
    const SegmentSolution sol = solve_segment(k, p, 3.7);
    ASSERT_EQ(sol.status, SolveStatus::kOk);
    expect_conditions_met(k, p, sol.segment, 1e-9);
  }
}

TEST(SegmentQp, InternalDynamicsResidualIsTinyAlongTheSolution) {
  // Reconstruct theta = x/r - phi from the output states and differentiate numerically.
  const FlatConstants k = cmu();
  const SegmentSolution sol = solve_segment(k, recovery(1.0, 0.02), 4.0);
  ASSERT_EQ(sol.status, SolveStatus::kOk);
  auto state_at = [&](double t) { return from_flat(k, sol.segment.jet(t)); };
  EXPECT_LT(test::internal_dynamics_residual(k, state_at, 0.05, 3.95, 0.05, 2e-3), 1e-8);
}

TEST(SegmentQp, FreeConditionsAreAtTheOptimum) {
  // Perturbations that keep every fixed condition never lower the crackle.
  const FlatConstants k = cmu();
  const double duration = 3.0;
  const AxisProblem p = recovery(0.8, 0.0);
  const SegmentSolution sol = solve_segment(k, p, duration);
  ASSERT_EQ(sol.status, SolveStatus::kOk);
  const Eigen::MatrixXd a = test::condition_matrix(k, p, duration);
  const Eigen::MatrixXd null_space = Eigen::FullPivLU<Eigen::MatrixXd>(a).kernel();
  ASSERT_EQ(null_space.cols(), 1);  // 9 independent conditions leave one free direction
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::VectorXd c = test::as_vector(sol.segment.coefficients);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd delta = null_space * Eigen::VectorXd::NullaryExpr(null_space.cols(), [&] { return n(rng); });
    for (double eps : {1e-3, 1e-1, 1.0}) {
      Coefficients perturbed;
      for (int i = 0; i < 10; ++i) perturbed[i] = c(i) + eps * delta(i);
      EXPECT_GE(test::crackle_by_quadrature(perturbed, duration), sol.cost * (1 - 1e-12));
      Segment check{perturbed, duration};
      expect_conditions_met(k, p, check, 1e-8);
    }
  }
}

TEST(SegmentQp, CostIsTheCrackleIntegral) {
  const FlatConstants k = cmu();
  const SegmentSolution sol = solve_segment(k, rest_to_rest(0.0, 1.0), 2.0);
  ASSERT_EQ(sol.status, SolveStatus::kOk);
  EXPECT_NEAR(sol.cost, test::crackle_by_quadrature(sol.segment.coefficients, 2.0), 1e-9 * sol.cost);
}

TEST(SegmentQp, RecoveryWithFreeFinalPositionStopsAhead) {
  const FlatConstants k = cmu();
  const SegmentSolution sol = solve_segment(k, recovery(1.0, 0.0), 4.0);
  ASSERT_EQ(sol.status, SolveStatus::kOk);
  const AxisState end = from_flat(k, sol.segment.jet(4.0));
  EXPECT_GT(end.x_m, 0.5);  // moving forward at 1 m/s, it stops ahead of where it started
  EXPECT_NEAR(end.v_mps, 0.0, 1e-9);
}

TEST(SegmentQp, FlatOutputAndBallAngleConditionsAreHonoured) {
  const FlatConstants k = cmu();
  AxisProblem p;
  p.add(at_start(Quantity::kFlatOutput, 0.2));
  p.add(at_start(Quantity::kBallAngle, 0.5));
  p.add(at_start(Quantity::kBallAngleRate, -1.0));
  p.add(at_start(Quantity::kLeanRate, 0.0));
  p.add(at_start(Quantity::kLeanAccel, 0.0));
  p.add(at_end(Quantity::kVelocity, 0.0));
  p.add(at_end(Quantity::kLean, 0.0));
  const SegmentSolution sol = solve_segment(k, p, 2.0);
  ASSERT_EQ(sol.status, SolveStatus::kOk);
  expect_conditions_met(k, p, sol.segment, 1e-9);
}

TEST(SegmentQp, GeneralLinearConditionsInTheMiddleAreMet) {
  const FlatConstants k = cmu();
  AxisProblem p;
  for (Quantity q :
       {Quantity::kPosition, Quantity::kVelocity, Quantity::kLean, Quantity::kLeanRate, Quantity::kLeanAccel}) {
    p.add(at_start(q, 0.0));
  }
  p.add(at_end(Quantity::kVelocity, 0.0));
  p.add(at_end(Quantity::kLean, 0.0));
  // Pass through x = 0.8 at mid-time and make S' + 0.5 S''' = 0.4 there.
  AxisProblem q = p;
  q.add({0.5, false, Quantity::kPosition, {}, 0.8});
  q.add(general_condition(0.5, {0.0, 1.0, 0.0, 0.5, 0.0}, 0.4));
  const SegmentSolution sol = solve_segment(k, q, 3.0);
  ASSERT_EQ(sol.status, SolveStatus::kOk);
  expect_conditions_met(k, q, sol.segment, 1e-9);
  EXPECT_GT(sol.cost, solve_segment(k, p, 3.0).cost);  // more conditions cost more
}

TEST(SegmentQp, FewerThanFiveConditionsAreUnderdetermined) {
  AxisProblem p;
  p.add(at_start(Quantity::kPosition, 0.0));
  p.add(at_start(Quantity::kVelocity, 0.0));
  p.add(at_end(Quantity::kPosition, 1.0));
  p.add(at_end(Quantity::kVelocity, 0.0));
  EXPECT_EQ(solve_segment(cmu(), p, 2.0).status, SolveStatus::kUnderdetermined);
}

TEST(SegmentQp, ConditionsThatLeavePositionFreeAreUnderdetermined) {
  // Only lean quantities: S and S' stay free (any constant offset and slope costs nothing).
  AxisProblem p;
  for (Quantity q : {Quantity::kLean, Quantity::kLeanRate, Quantity::kLeanAccel}) {
    p.add(at_start(q, 0.0));
    p.add(at_end(q, 0.0));
  }
  EXPECT_EQ(solve_segment(cmu(), p, 2.0).status, SolveStatus::kUnderdetermined);
}

TEST(SegmentQp, MoreIndependentConditionsThanCoefficientsAreInconsistent) {
  AxisProblem p = rest_to_rest(0.0, 1.0);  // ten conditions already fix the nonic
  p.add({0.5, false, Quantity::kPosition, {}, 0.8});
  EXPECT_EQ(solve_segment(cmu(), p, 3.0).status, SolveStatus::kInconsistent);
}

TEST(SegmentQp, ContradictoryConditionsAreInconsistent) {
  AxisProblem p = rest_to_rest(0.0, 1.0);
  p.add(at_end(Quantity::kPosition, 2.0));
  EXPECT_EQ(solve_segment(cmu(), p, 2.0).status, SolveStatus::kInconsistent);
  AxisProblem q = rest_to_rest(0.0, 1.0);
  q.add(general_condition(0.3, {0, 0, 0, 0, 0}, 1.0));  // 0 = 1
  EXPECT_EQ(solve_segment(cmu(), q, 2.0).status, SolveStatus::kInconsistent);
}

TEST(SegmentQp, RedundantButConsistentConditionsAreFine) {
  AxisProblem p = rest_to_rest(0.0, 1.0);
  p.add(at_end(Quantity::kPosition, 1.0));
  p.add(at_start(Quantity::kFlatOutput, 0.0));  // implied by x = 0 and lean = 0
  const SegmentSolution sol = solve_segment(cmu(), p, 2.0);
  ASSERT_EQ(sol.status, SolveStatus::kOk);
  expect_conditions_met(cmu(), p, sol.segment, 1e-9);
}

TEST(SegmentQp, InvalidInputsAreRejected) {
  const FlatConstants k = cmu();
  EXPECT_EQ(solve_segment(k, rest_to_rest(0, 1), 0.0).status, SolveStatus::kInvalidInput);
  EXPECT_EQ(solve_segment(k, rest_to_rest(0, 1), -1.0).status, SolveStatus::kInvalidInput);
  EXPECT_EQ(solve_segment(k, rest_to_rest(0, 1), NAN).status, SolveStatus::kInvalidInput);
  EXPECT_EQ(solve_segment(k, rest_to_rest(0, NAN), 2.0).status, SolveStatus::kInvalidInput);
  EXPECT_EQ(solve_segment(k, rest_to_rest(0, INFINITY), 2.0).status, SolveStatus::kInvalidInput);
  AxisProblem p = rest_to_rest(0, 1);
  p.add({1.5, false, Quantity::kPosition, {}, 0.0});
  EXPECT_EQ(solve_segment(k, p, 2.0).status, SolveStatus::kInvalidInput);
}

TEST(SegmentQp, AFullProblemRefusesMoreConditions) {
  AxisProblem p;
  for (int i = 0; i < kMaxConditions; ++i) EXPECT_TRUE(p.add(at_start(Quantity::kPosition, 0.0)));
  EXPECT_FALSE(p.add(at_start(Quantity::kPosition, 0.0)));
  EXPECT_EQ(p.size(), kMaxConditions);
}

TEST(SegmentQp, SolutionMatchesAnIndependentDenseKkt) {
  const FlatConstants k = cmu();
  const double duration = 2.5;
  const AxisProblem p = recovery(0.6, -0.01);
  const SegmentSolution sol = solve_segment(k, p, duration);
  ASSERT_EQ(sol.status, SolveStatus::kOk);
  const Eigen::MatrixXd a = test::condition_matrix(k, p, duration);
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(10, 10);
  const auto table = crackle_hessian();
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) h(i, j) = table[i][j];
  const int m = p.size();
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(10 + m, 10 + m);
  kkt.topLeftCorner(10, 10) = 2 * h / h(9, 9);  // same minimizer, a balanced matrix
  kkt.topRightCorner(10, m) = a.transpose();
  kkt.bottomLeftCorner(m, 10) = a;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(10 + m);
  for (int i = 0; i < m; ++i) rhs(10 + i) = p[i].value;
  const Eigen::VectorXd dense = kkt.colPivHouseholderQr().solve(rhs);
  for (int i = 0; i < 10; ++i) EXPECT_NEAR(sol.segment.coefficients[i], dense(i), 1e-8 * (1 + std::abs(dense(i))));
}

/// The minimum-crackle coefficients of a problem by a dense KKT solve in long double: the reference.
Eigen::Matrix<long double, 10, 1> long_double_kkt(const FlatConstants& k, const AxisProblem& p, double duration) {
  using MatL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const int m = p.size();
  MatL kkt = MatL::Zero(10 + m, 10 + m);
  const auto h = crackle_hessian();
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) kkt(i, j) = 2.0L * h[i][j] / h[9][9];
  Eigen::Matrix<long double, Eigen::Dynamic, 1> rhs = Eigen::Matrix<long double, Eigen::Dynamic, 1>::Zero(10 + m);
  for (int r = 0; r < m; ++r) {
    // The row in long double too: sum_j w_j T^-j d^j/ds^j s^i at s = 0 or 1.
    const FlatJet w = p[r].general ? p[r].weights : jet_weights(k, p[r].quantity);
    for (int i = 0; i < 10; ++i) {
      long double value = 0.0L, time_scale = 1.0L;
      for (int j = 0; j < 5 && j <= i; ++j, time_scale /= duration) {
        const long double monomial = p[r].s == 0.0 ? (i == j ? falling_factorial(i, j) : 0.0) : falling_factorial(i, j);
        value += w[j] * time_scale * monomial;
      }
      kkt(10 + r, i) = kkt(i, 10 + r) = value;
    }
    rhs(10 + r) = p[r].value;
  }
  const Eigen::Matrix<long double, Eigen::Dynamic, 1> x = kkt.fullPivLu().solve(rhs);
  return x.head<10>();
}

TEST(SegmentQp, PrecomputedOperatorsAgreeWithALongDoubleReferenceToTwelveDigits) {
  const FlatConstants k = cmu();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Quantity kAll[5] = {Quantity::kPosition, Quantity::kVelocity, Quantity::kLean, Quantity::kLeanRate,
                            Quantity::kLeanAccel};
  // All ten; end position free; the recovery pattern (end at rest and upright, anywhere).
  for (int end_free_mask : {0, 1}) {
    for (int trial = 0; trial < 20; ++trial) {
      AxisProblem p;
      const double duration = 0.5 + 2.0 * (u(rng) + 1.0);
      for (int end = 0; end < 2; ++end) {
        for (int q = 0; q < 5; ++q) {
          if (end == 1 && (end_free_mask & (1 << q))) continue;
          const bool recovery_end = end == 1 && trial % 2 == 1 && q > 0;  // at rest and upright
          const double value = recovery_end ? 0.0 : q == 0 ? 3.0 * u(rng) : q == 1 ? 0.8 * u(rng) : 0.05 * u(rng);
          p.add(end == 0 ? at_start(kAll[q], value) : at_end(kAll[q], value));
        }
      }
      const SegmentSolution fast = solve_segment(k, p, duration);
      ASSERT_EQ(fast.status, SolveStatus::kOk);
      const auto reference = long_double_kkt(k, p, duration);
      long double scale = 0.0L;
      for (int i = 0; i < 10; ++i) scale = std::max(scale, std::abs(reference(i)));
      for (int i = 0; i < 10; ++i) {
        EXPECT_NEAR(fast.segment.coefficients[i], double(reference(i)), double(1e-12L * scale))
            << "pattern " << end_free_mask << " trial " << trial << " c" << i;
      }
    }
  }
}

}  // namespace
}  // namespace flatnav
