#pragma once
// A nonic polynomial segment of the flat output on unit time, and its
// evaluation and time scaling. S(t) = sum_k c_k s^k with s = t / duration_s,
// so d^j S / dt^j = duration_s^-j d^j S / ds^j. Unit time keeps the
// coefficients well conditioned (the paper's remark on t^9).

#include <array>

#include "flatnav/primitives/flat_map.hpp"

namespace flatnav {

inline constexpr int kNumCoefficients = 10;
using Coefficients = std::array<double, kNumCoefficients>;

/// k! / (k - j)!, the factor a j-th derivative brings to s^k.
constexpr double falling_factorial(int k, int j) {
  double value = 1.0;
  for (int i = 0; i < j; ++i) value *= static_cast<double>(k - i);
  return value;
}

/// One axis: a nonic in S over [0, duration_s].
struct Segment {
  Coefficients coefficients{};  ///< c_0..c_9 on unit time, S in metres.
  double duration_s = 1.0;

  /// d^order S / dt^order at time t_s (seconds from the segment start). Orders above 9 are 0.
  /// t_s outside [0, duration_s] extrapolates the polynomial.
  [[nodiscard]] double derivative(double t_s, int order) const;

  /// (S, S', S'', S''', S'''') at t_s.
  [[nodiscard]] FlatJet jet(double t_s) const;

  /// Integral of (S^(5))^2 dt over the segment: the crackle cost.
  [[nodiscard]] double crackle_cost() const;
};

/// Two axes with shared timing: x and y are planned independently.
struct PlanarSegment {
  Segment x;
  Segment y;
  [[nodiscard]] double duration_s() const { return x.duration_s; }
};

/// Both axes' jets at t_s: each equal to its Segment::jet(t_s), computed side by side.
[[nodiscard]] std::array<FlatJet, 2> planar_jets(const PlanarSegment& segment, double t_s);

/// Both axes' crackle costs summed: x.crackle_cost() + y.crackle_cost(), computed side by side.
[[nodiscard]] double planar_crackle_cost(const PlanarSegment& segment);

/// d^order/ds^order of sum_k c_k s^k on unit time.
[[nodiscard]] double unit_derivative(const Coefficients& c, double s, int order);

/// Row r with r . c = d^order/ds^order of the polynomial at unit time s.
[[nodiscard]] Coefficients monomial_derivative_row(double s, int order);

/// The same unit-time polynomial stretched to new_duration_s: every derivative of
/// order j at the corresponding instant is scaled by (duration_s / new_duration_s)^j.
/// Precondition: new_duration_s > 0.
[[nodiscard]] Segment retimed(const Segment& segment, double new_duration_s);
[[nodiscard]] PlanarSegment retimed(const PlanarSegment& segment, double new_duration_s);

/// The first duration_s of the segment as a segment of its own, exactly: the same S(t) for t in
/// [0, duration_s], its unit-time coefficients rescaled (c_k (duration_s / T)^k).
/// Precondition: 0 < duration_s.
[[nodiscard]] Segment truncated(const Segment& segment, double duration_s);
[[nodiscard]] PlanarSegment truncated(const PlanarSegment& segment, double duration_s);

/// The segment from from_s to its end as a segment of its own, exactly: the same S(from_s + t) for t in
/// [0, duration_s - from_s] (the unit-time polynomial shifted to start at from_s and rescaled).
/// Precondition: 0 <= from_s < duration_s.
[[nodiscard]] Segment tail(const Segment& segment, double from_s);
[[nodiscard]] PlanarSegment tail(const PlanarSegment& segment, double from_s);

}  // namespace flatnav
