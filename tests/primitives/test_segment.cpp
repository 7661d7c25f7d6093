#include <gtest/gtest.h>

#include <cmath>

#include "../test_support.hpp"
#include "flatnav/primitives/segment.hpp"

namespace flatnav {
namespace {

const Segment kSample{{0.2, -0.1, 0.5, 0.3, -0.8, 0.6, 0.1, -0.4, 0.2, -0.05}, 2.5};

TEST(Segment, DerivativesMatchFiniteDifferencesOfTheLowerOrder) {
  const double h = 1e-4;
  for (int order = 1; order <= 9; ++order) {
    for (double t : {0.0, 0.3, 1.1, 2.5}) {
      const double numeric = (kSample.derivative(t + h, order - 1) - kSample.derivative(t - h, order - 1)) / (2 * h);
      const double scale = 1.0 + std::abs(kSample.derivative(t, order));
      EXPECT_NEAR(kSample.derivative(t, order), numeric, 1e-6 * scale) << "order " << order << " t " << t;
    }
  }
}

TEST(Segment, ValueIsThePolynomialInUnitTime) {
  const double t = 1.7, s = t / kSample.duration_s;
  double direct = 0.0;
  for (int k = 0; k < 10; ++k) direct += kSample.coefficients[k] * std::pow(s, k);
  EXPECT_NEAR(kSample.derivative(t, 0), direct, 1e-14);
}

TEST(Segment, OrdersAboveNineVanish) {
  EXPECT_EQ(kSample.derivative(1.0, 10), 0.0);
  EXPECT_EQ(kSample.derivative(1.0, 12), 0.0);
}

TEST(Segment, JetHoldsTheFirstFiveDerivatives) {
  const FlatJet jet = kSample.jet(0.9);
  for (int j = 0; j < 5; ++j) EXPECT_DOUBLE_EQ(jet[j], kSample.derivative(0.9, j));
}

TEST(Segment, PlanarJetsAndCostAreEachAxisOwn) {
  const Segment other{{-1.0, 0.4, 0.05, -0.2, 0.3, -0.1, 0.7, 0.02, -0.3, 0.11}, 2.5};
  const PlanarSegment planar{kSample, other};
  for (double t : {0.0, 0.37, 1.25, 2.5, 3.1}) {
    const auto [x, y] = planar_jets(planar, t);
    EXPECT_EQ(x, kSample.jet(t)) << "t " << t;  // to the bit: the same arithmetic
    EXPECT_EQ(y, other.jet(t)) << "t " << t;
  }
  EXPECT_EQ(planar_crackle_cost(planar), kSample.crackle_cost() + other.crackle_cost());  // to the bit
  // Axes of different durations are each evaluated on their own time.
  const PlanarSegment uneven{kSample, Segment{other.coefficients, 1.5}};
  EXPECT_EQ(planar_jets(uneven, 1.2)[1], (Segment{other.coefficients, 1.5}.jet(1.2)));
  EXPECT_EQ(planar_crackle_cost(uneven), (kSample.crackle_cost() + Segment{other.coefficients, 1.5}.crackle_cost()));
}

TEST(Segment, MonomialRowDotCoefficientsIsTheUnitDerivative) {
  for (int order = 0; order < 10; ++order) {
    const Coefficients row = monomial_derivative_row(0.4, order);
    double dot = 0.0;
    for (int k = 0; k < 10; ++k) dot += row[k] * kSample.coefficients[k];
    EXPECT_NEAR(dot, unit_derivative(kSample.coefficients, 0.4, order), 1e-12);
  }
}

TEST(Segment, CrackleCostEqualsTheIntegralOfTheFifthDerivativeSquared) {
  EXPECT_NEAR(kSample.crackle_cost(), test::crackle_by_quadrature(kSample.coefficients, kSample.duration_s),
              1e-10 * kSample.crackle_cost());
}

TEST(Segment, RetimingScalesEachDerivativeByThePowerOfTheRatio) {
  const double factor = 1.8;
  const Segment slow = retimed(kSample, kSample.duration_s * factor);
  for (int order = 0; order <= 6; ++order) {
    for (double t : {0.0, 0.8, 2.5}) {
      EXPECT_NEAR(slow.derivative(factor * t, order), kSample.derivative(t, order) * std::pow(factor, -order),
                  1e-12 * (1 + std::abs(kSample.derivative(t, order))));
    }
  }
  // Crackle is the fifth derivative squared over a longer time: factor^-9.
  EXPECT_NEAR(slow.crackle_cost(), kSample.crackle_cost() * std::pow(factor, -9), 1e-12 * kSample.crackle_cost());
}

TEST(Segment, ATruncatedSegmentIsTheSameCurveOverItsShorterSpan) {
  Segment s;
  for (int i = 0; i < kNumCoefficients; ++i) s.coefficients[i] = 0.3 * std::sin(1.7 * i + 0.4);
  s.duration_s = 2.5;
  const Segment head = truncated(s, 0.9);
  EXPECT_EQ(head.duration_s, 0.9);
  for (double t : {0.0, 0.2, 0.45, 0.77, 0.9}) {
    for (int order = 0; order <= 5; ++order) {
      EXPECT_NEAR(head.derivative(t, order), s.derivative(t, order), 1e-10 * (1 + std::abs(s.derivative(t, order))))
          << "t " << t << " order " << order;
    }
  }
}

TEST(Segment, TheTailFromAnInstantIsTheSameCurveFromThere) {
  Segment s;
  for (int i = 0; i < kNumCoefficients; ++i) s.coefficients[i] = 0.3 * std::sin(1.7 * i + 0.4);
  s.duration_s = 2.5;
  for (double from : {0.0, 0.7, 2.1}) {
    const Segment rest = tail(s, from);
    EXPECT_NEAR(rest.duration_s, 2.5 - from, 1e-15);
    for (double t : {0.0, 0.15, 0.3, 0.4}) {
      for (int order = 0; order <= 5; ++order) {
        const double expected = s.derivative(from + t, order);
        EXPECT_NEAR(rest.derivative(t, order), expected, 1e-9 * (1 + std::abs(expected)))
            << "from " << from << " t " << t << " order " << order;
      }
    }
    EXPECT_NEAR(rest.derivative(rest.duration_s, 0), s.derivative(2.5, 0), 1e-10);
  }
}

}  // namespace
}  // namespace flatnav
