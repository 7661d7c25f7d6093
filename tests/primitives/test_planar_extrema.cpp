// The extrema of planar curves (lean, speed) against dense evaluation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "flatnav/primitives/planar_extrema.hpp"

namespace flatnav {
namespace {

double dense_max_norm(const PlanarPolynomial& p, int samples) {
  double best = 0.0;
  for (int i = 0; i <= samples; ++i) {
    const double s = double(i) / samples;
    double x = 0.0, y = 0.0;
    for (int k = kNumCoefficients - 1; k >= 0; --k) x = x * s + p.x[k], y = y * s + p.y[k];
    best = std::max(best, std::hypot(x, y));
  }
  return best;
}

TEST(PlanarExtrema, MaxNormMatchesDenseEvaluationOnRandomCurves) {
  std::mt19937 rng(11);
  std::normal_distribution<double> coefficient(0.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    PlanarPolynomial p;
    // Scaled like a unit-time nonic's derivatives: higher terms larger, so interior peaks are common.
    for (int k = 0; k < kNumCoefficients; ++k) p.x[k] = coefficient(rng) * (1 + k), p.y[k] = coefficient(rng) * (1 + k);
    const double dense = dense_max_norm(p, 200000);
    const double found = max_norm(p);
    // Never below what dense evaluation sees (less its own grid error), never above the true maximum.
    EXPECT_GE(found, dense * (1 - 1e-9)) << trial;
    EXPECT_LE(found, dense * (1 + 1e-9)) << trial;
  }
}

TEST(PlanarExtrema, AnInteriorPeakIsFoundToMachinePrecision) {
  // x(s) = 1 - (s - 0.3)^2 * 4, y = 0: the maximum 1 at s = 0.3, between samples.
  PlanarPolynomial p;
  p.x[0] = 1 - 4 * 0.09, p.x[1] = 8 * 0.3, p.x[2] = -4;
  EXPECT_NEAR(max_norm(p), 1.0, 1e-14);
}

}  // namespace
}  // namespace flatnav
