// The extrema of planar curves (lean, speed) against dense evaluation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>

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

}  // namespace
}  // namespace flatnav
