// The Bernstein basis: binomials against Pascal's rule and the change of basis against evaluation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "flatnav/primitives/detail/bernstein.hpp"

namespace flatnav {
namespace {

TEST(Bernstein, BinomialsAreTheFactorialRatios) {
  for (int n = 0; n <= detail::kMaxBernsteinDegree; ++n) {
    for (int k = 0; k <= n; ++k) {
      EXPECT_EQ(detail::binomial(n, k),
                std::round(std::tgamma(n + 1.0) / (std::tgamma(k + 1.0) * std::tgamma(n - k + 1.0))))
          << n << " " << k;
    }
  }
}

TEST(Bernstein, TheCoefficientsReproduceThePolynomialAndBoundIt) {
  std::mt19937 rng(5);
  std::normal_distribution<double> coefficient(0.0, 1.0);
  std::uniform_real_distribution<double> at(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::array<double, kNumCoefficients> a{};
    for (int k = 0; k <= 7; ++k) a[k] = coefficient(rng);  // degree 7, as a lean curve
    const std::array<double, 8> b = detail::to_bernstein<7>(a);
    double lowest = b[0], highest = b[0];
    for (const double c : b) lowest = std::min(lowest, c), highest = std::max(highest, c);
    for (int i = 0; i < 20; ++i) {
      const double s = at(rng);
      double monomial = 0.0, bernstein = 0.0;
      for (int k = 7; k >= 0; --k) monomial = monomial * s + a[k];
      for (int j = 0; j <= 7; ++j) bernstein += b[j] * detail::binomial(7, j) * std::pow(s, j) * std::pow(1 - s, 7 - j);
      EXPECT_NEAR(bernstein, monomial, 1e-12 * (1 + std::abs(monomial)));
      EXPECT_GE(monomial, lowest - 1e-12);
      EXPECT_LE(monomial, highest + 1e-12);
    }
    double at_one = 0.0;
    for (const double c : a) at_one += c;
    EXPECT_EQ(b[0], a[0]);
    EXPECT_NEAR(b[7], at_one, 1e-13 * (1 + std::abs(at_one)));
  }
}

}  // namespace
}  // namespace flatnav
