#include "flatnav/primitives/segment.hpp"

#include <Eigen/Core>
#include <cmath>

#include "flatnav/primitives/detail/bernstein.hpp"

namespace flatnav {
namespace {

constexpr auto kFallingFactorials = [] {
  std::array<std::array<double, kNumCoefficients>, kNumCoefficients> table{};
  for (int k = 0; k < kNumCoefficients; ++k)
    for (int j = 0; j <= k; ++j) table[k][j] = falling_factorial(k, j);
  return table;
}();

}  // namespace

double unit_derivative(const Coefficients& c, double s, int order) {
  if (order < 0 || order >= kNumCoefficients) return 0.0;
  double value = 0.0;
  for (int k = kNumCoefficients - 1; k >= order; --k) value = value * s + kFallingFactorials[k][order] * c[k];
  return value;
}

Coefficients monomial_derivative_row(double s, int order) {
  Coefficients row{};
  if (order < 0 || order >= kNumCoefficients) return row;
  double power = 1.0;
  for (int k = order; k < kNumCoefficients; ++k) {
    row[k] = falling_factorial(k, order) * power;
    power *= s;
  }
  return row;
}

double Segment::derivative(double t_s, int order) const {
  return unit_derivative(coefficients, t_s / duration_s, order) * std::pow(duration_s, -order);
}

FlatJet Segment::jet(double t_s) const {
  const double s = t_s / duration_s;
  const double inv_t = 1.0 / duration_s;
  FlatJet jet{};
  double scale = 1.0;
  for (int j = 0; j < 5; ++j) {
    jet[j] = unit_derivative(coefficients, s, j) * scale;
    scale *= inv_t;
  }
  return jet;
}

std::array<FlatJet, 2> planar_jets(const PlanarSegment& segment, double t_s) {
  const Segment &x = segment.x, &y = segment.y;
  if (x.duration_s != y.duration_s) return {x.jet(t_s), y.jet(t_s)};
  // Segment::jet's arithmetic, lane by lane (so equal to it to the bit): the simulation's reference
  // evaluates this every control step.
  using Pair = Eigen::Array2d;
  const double s = t_s / x.duration_s, inv_t = 1.0 / x.duration_s;
  std::array<FlatJet, 2> jets{};
  double scale = 1.0;
  for (int j = 0; j < 5; ++j) {
    Pair value = Pair::Zero();
    for (int k = kNumCoefficients - 1; k >= j; --k) {
      value = value * s + kFallingFactorials[k][j] * Pair(x.coefficients[k], y.coefficients[k]);
    }
    jets[0][j] = value(0) * scale, jets[1][j] = value(1) * scale;
    scale *= inv_t;
  }
  return jets;
}

/// integral_0^1 (d^5 S/ds^5)^2 ds = c[5..9]' W c[5..9].
constexpr auto kCrackleWeights = [] {
  std::array<std::array<double, 5>, 5> w{};
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) w[i][j] = falling_factorial(i + 5, 5) * falling_factorial(j + 5, 5) / (i + j + 1);
  return w;
}();

double Segment::crackle_cost() const {
  // The unit-time integral in closed form, then T^-9 for physical time.
  double unit_cost = 0.0;
  for (int i = 0; i < 5; ++i) {
    double row = 0.0;
    for (int j = 0; j < 5; ++j) row += kCrackleWeights[i][j] * coefficients[j + 5];
    unit_cost += row * coefficients[i + 5];
  }
  const double t2 = duration_s * duration_s, t4 = t2 * t2;
  return unit_cost / (t4 * t4 * duration_s);
}

double planar_crackle_cost(const PlanarSegment& segment) {
  const Segment &x = segment.x, &y = segment.y;
  if (x.duration_s != y.duration_s) return x.crackle_cost() + y.crackle_cost();
  // crackle_cost()'s arithmetic, lane by lane.
  using Pair = Eigen::Array2d;
  Pair unit_cost = Pair::Zero();
  for (int i = 0; i < 5; ++i) {
    Pair row = Pair::Zero();
    for (int j = 0; j < 5; ++j) row += kCrackleWeights[i][j] * Pair(x.coefficients[j + 5], y.coefficients[j + 5]);
    unit_cost += row * Pair(x.coefficients[i + 5], y.coefficients[i + 5]);
  }
  const double t2 = x.duration_s * x.duration_s, t4 = t2 * t2, t9 = t4 * t4 * x.duration_s;
  return unit_cost(0) / t9 + unit_cost(1) / t9;
}

Segment retimed(const Segment& segment, double new_duration_s) { return {segment.coefficients, new_duration_s}; }

PlanarSegment retimed(const PlanarSegment& segment, double new_duration_s) {
  return {retimed(segment.x, new_duration_s), retimed(segment.y, new_duration_s)};
}

Segment truncated(const Segment& segment, double duration_s) {
  Segment out{segment.coefficients, duration_s};
  const double ratio = duration_s / segment.duration_s;
  double power = 1.0;
  for (double& c : out.coefficients) c *= power, power *= ratio;
  return out;
}

PlanarSegment truncated(const PlanarSegment& segment, double duration_s) {
  return {truncated(segment.x, duration_s), truncated(segment.y, duration_s)};
}

Segment tail(const Segment& segment, double from_s) {
  // s = a + b u: sum_m c_m (a + b u)^m = sum_k u^k b^k sum_{m >= k} C(m, k) a^(m - k) c_m.
  const double a = from_s / segment.duration_s, b = 1.0 - a;
  Segment out{{}, segment.duration_s - from_s};
  double b_power = 1.0;
  for (int k = 0; k < kNumCoefficients; ++k) {
    double sum = 0.0, a_power = 1.0;  // a^(m - k) from m = k
    for (int m = k; m < kNumCoefficients; ++m, a_power *= a)
      sum += detail::binomial(m, k) * a_power * segment.coefficients[m];
    out.coefficients[k] = b_power * sum;
    b_power *= b;
  }
  return out;
}

PlanarSegment tail(const PlanarSegment& segment, double from_s) {
  return {tail(segment.x, from_s), tail(segment.y, from_s)};
}

}  // namespace flatnav
