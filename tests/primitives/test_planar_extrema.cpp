// The extrema of planar curves (lean, speed) against dense evaluation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "flatnav/primitives/planar_extrema.hpp"

namespace flatnav {
namespace {

/// max |p(s)| over samples + 1 evenly spaced s in [0, 1], and where it is.
std::pair<double, double> dense_max_norm(const PlanarPolynomial& p, int samples) {
  double best = 0.0, at = 0.0;
  for (int i = 0; i <= samples; ++i) {
    const double s = double(i) / samples;
    double x = 0.0, y = 0.0;
    for (int k = kNumCoefficients - 1; k >= 0; --k) x = x * s + p.x[k], y = y * s + p.y[k];
    if (std::hypot(x, y) > best) best = std::hypot(x, y), at = s;
  }
  return {best, at};
}

TEST(PlanarExtrema, MaxNormMatchesDenseEvaluationOnRandomCurves) {
  std::mt19937 rng(11);
  std::normal_distribution<double> coefficient(0.0, 1.0);
  std::uniform_real_distribution<double> peak_at(0.05, 0.95);
  int interior = 0;
  for (int trial = 0; trial < 100; ++trial) {
    PlanarPolynomial p;
    const bool peaked = trial % 2 == 1;
    const double scale = peaked ? 0.1 : 1.0;
    for (int k = 0; k < kNumCoefficients; ++k) {
      p.x[k] = scale * coefficient(rng) * (1 + k), p.y[k] = scale * coefficient(rng) * (1 + k);
    }
    if (peaked) {
      // Every other curve: small random terms on a tall peak -a (s - s0)^2 + b inside [0, 1].
      const double s0 = peak_at(rng), a = 40.0, b = 30.0;
      p.x[0] += b - a * s0 * s0, p.x[1] += 2 * a * s0, p.x[2] -= a;
    }
    const auto [dense, at] = dense_max_norm(p, 200000);
    interior += at > 0.0 && at < 1.0;
    const double found = max_norm(p);
    // The method's own error is far below 1e-9; dense evaluation sits below the true maximum by its
    // grid error, far below 1e-9 too at this spacing.
    EXPECT_GE(found, dense * (1 - 1e-9)) << trial;
    EXPECT_LE(found, dense * (1 + 1e-9)) << trial;
  }
  EXPECT_GE(interior, 50);  // the refinement, not the samples' ends, is what was tested
}

TEST(PlanarExtrema, AnInteriorPeakIsFoundToMachinePrecision) {
  // x(s) = 1 - (s - 0.3)^2 * 4, y = 0: the maximum 1 at s = 0.3, between samples.
  PlanarPolynomial p;
  p.x[0] = 1 - 4 * 0.09, p.x[1] = 8 * 0.3, p.x[2] = -4;
  EXPECT_NEAR(max_norm(p), 1.0, 1e-14);
}

TEST(PlanarExtrema, MaxNormMatchesDenseEvaluationAtTheLeanAndSpeedDegrees) {
  // Lean curves are of degree 7 and speed curves of degree 8: the top coefficients are zero.
  std::mt19937 rng(23);
  std::normal_distribution<double> coefficient(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int degree = trial % 2 == 0 ? 7 : 8;
    PlanarPolynomial p;
    for (int k = 0; k <= degree; ++k) p.x[k] = coefficient(rng) * (1 + k), p.y[k] = coefficient(rng) * (1 + k);
    const double dense = dense_max_norm(p, 200000).first;
    EXPECT_GE(max_norm(p), dense * (1 - 1e-9)) << trial;
    EXPECT_LE(max_norm(p), dense * (1 + 1e-9)) << trial;
  }
}

/// Coefficients in s of the product of two polynomials in s.
std::vector<double> times(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> c(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  }
  return c;
}

TEST(PlanarExtrema, AnEquioscillatingCurveIsNotFooledByItsEightEqualPeaks) {
  // x(s) = T7(u) (1 + 1e-3 (1 - u^2)), u = 2s - 1: Chebyshev's T7 touches +-1 eight times; the
  // factor lifts the two peaks nearest the middle (u = +-cos(3 pi / 7)) above the rest by 1e-3.
  const std::vector<double> u{-1.0, 2.0};
  std::vector<double> t_prev{1.0}, t = u;  // T0, T1
  for (int n = 2; n <= 7; ++n) {
    std::vector<double> next = times(u, t);  // T_n = 2 u T_{n-1} - T_{n-2}
    for (double& c : next) c *= 2.0;
    for (std::size_t k = 0; k < t_prev.size(); ++k) next[k] -= t_prev[k];
    t_prev = t, t = next;
  }
  std::vector<double> lift = times(u, u);
  for (double& c : lift) c *= -1e-3;
  lift[0] += 1.0 + 1e-3;
  const std::vector<double> x = times(t, lift);
  ASSERT_EQ(x.size(), std::size_t{kNumCoefficients});
  PlanarPolynomial p;
  for (int k = 0; k < kNumCoefficients; ++k) p.x[k] = x[k];
  const auto [dense, at] = dense_max_norm(p, 2000000);
  ASSERT_GT(dense, 1.0009);  // the lifted peaks, not the ends, hold the maximum
  ASSERT_GT(std::abs(2 * at - 1), 0.2);
  ASSERT_LT(std::abs(2 * at - 1), 0.25);
  // The grid misses the peak by up to 6e-12 here (spacing 5e-7, curvature 200).
  EXPECT_GE(max_norm(p), dense);
  EXPECT_LE(max_norm(p), dense * (1 + 1e-11));
}

TEST(PlanarExtrema, CurvesAtRestAtBothEndsAreMeasuredToTheirPeak) {
  // A lean from rest to rest: triple zeros at both ends (lean, lean rate and lean acceleration 0),
  // where the coefficients of |p|^2 that should be zero carry only rounding. Two unequal humps.
  std::vector<double> rest{1.0};
  for (int i = 0; i < 3; ++i) rest = times(times(rest, {0.0, 1.0}), {1.0, -1.0});  // s^3 (1 - s)^3
  for (const double zero_at : {0.45, 0.5, 0.62}) {
    const std::vector<double> x = times(rest, {-100.0 * zero_at, 100.0});
    PlanarPolynomial p;
    for (std::size_t k = 0; k < x.size(); ++k) p.x[k] = x[k], p.y[k] = 0.2 * (k < rest.size() ? 100.0 * rest[k] : 0.0);
    const double dense = dense_max_norm(p, 200000).first;
    EXPECT_GE(max_norm(p), dense * (1 - 1e-12)) << zero_at;
    EXPECT_LE(max_norm(p), dense * (1 + 1e-9)) << zero_at;
  }
}

TEST(PlanarExtrema, FlatCurvesHaveTheirOwnNorm) {
  PlanarPolynomial zero;
  EXPECT_EQ(max_norm(zero), 0.0);
  PlanarPolynomial constant;
  constant.x[0] = 3.0, constant.y[0] = -4.0;
  EXPECT_NEAR(max_norm(constant), 5.0, 1e-15);
  PlanarPolynomial line;  // |(s, 1 - s)| is largest at the ends, 1
  line.x[1] = 1.0, line.y[0] = 1.0, line.y[1] = -1.0;
  EXPECT_NEAR(max_norm(line), 1.0, 1e-15);
}

TEST(PlanarExtrema, ANaNCoefficientAnywhereGivesNaN) {
  // A NaN in a high coefficient leaves b_0 = a_0 finite: it must not be dropped for the end value.
  for (int k = 0; k < kNumCoefficients; ++k) {
    PlanarPolynomial p;
    p.x[0] = 0.1, p.x[1] = 1.0;
    (k % 2 == 0 ? p.y : p.x)[k] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(std::isnan(max_norm(p))) << k;
  }
}

}  // namespace
}  // namespace flatnav
