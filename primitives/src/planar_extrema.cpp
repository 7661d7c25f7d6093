#include "flatnav/primitives/planar_extrema.hpp"

#include <algorithm>
#include <cmath>

namespace flatnav {
namespace {

constexpr int kSamples = 48;
constexpr int kGoldenIterations = 30;

double squared_norm(const PlanarPolynomial& p, double s) {
  double ax = p.x[kNumCoefficients - 1], ay = p.y[kNumCoefficients - 1];
  for (int k = kNumCoefficients - 2; k >= 0; --k) ax = ax * s + p.x[k], ay = ay * s + p.y[k];
  return ax * ax + ay * ay;
}

double golden_maximum(const PlanarPolynomial& p, double lo, double hi) {
  constexpr double kInvPhi = 0.6180339887498949;
  double a = lo, b = hi;
  double c = b - kInvPhi * (b - a), d = a + kInvPhi * (b - a);
  double fc = squared_norm(p, c), fd = squared_norm(p, d);
  for (int i = 0; i < kGoldenIterations; ++i) {
    if (fc > fd) {
      b = d, d = c, fd = fc;
      c = b - kInvPhi * (b - a);
      fc = squared_norm(p, c);
    } else {
      a = c, c = d, fc = fd;
      d = a + kInvPhi * (b - a);
      fd = squared_norm(p, d);
    }
  }
  return std::max(fc, fd);
}

/// Coefficients of weight * d^order/ds^order of the unit-time polynomial, added to `out`.
void add_derivative(const Coefficients& c, int order, double weight, std::array<double, kNumCoefficients>& out) {
  for (int k = order; k < kNumCoefficients; ++k) out[k - order] += weight * falling_factorial(k, order) * c[k];
}

}  // namespace

double max_norm(const PlanarPolynomial& curve) {
  double samples[kSamples];
  for (int i = 0; i < kSamples; ++i) samples[i] = squared_norm(curve, double(i) / (kSamples - 1));
  double best = std::max(samples[0], samples[kSamples - 1]);
  const double step = 1.0 / (kSamples - 1);
  for (int i = 1; i < kSamples - 1; ++i) {
    if (samples[i] >= samples[i - 1] && samples[i] >= samples[i + 1]) {
      best = std::max(best, golden_maximum(curve, (i - 1) * step, (i + 1) * step));
    }
  }
  return std::sqrt(best);
}

PlanarPolynomial lean_curve(const PlanarSegment& segment, double gravity_mps2) {
  const double t = segment.duration_s();
  const double weight = 1.0 / (gravity_mps2 * t * t);
  PlanarPolynomial curve;
  add_derivative(segment.x.coefficients, 2, weight, curve.x);
  add_derivative(segment.y.coefficients, 2, weight, curve.y);
  return curve;
}

PlanarPolynomial velocity_curve(const PlanarSegment& segment, const FlatConstants& k) {
  const double t = segment.duration_s();
  const double to_x = k.radius_m / k.lambda1;
  const double first = to_x / t;
  const double third = to_x * (k.lambda1 - k.lambda2) / (k.gravity_mps2 * t * t * t);
  PlanarPolynomial curve;
  for (auto [c, out] : {std::pair{&segment.x.coefficients, &curve.x}, std::pair{&segment.y.coefficients, &curve.y}}) {
    add_derivative(*c, 1, first, *out);
    add_derivative(*c, 3, third, *out);
  }
  return curve;
}

double max_combined_lean_rad(const PlanarSegment& segment, double gravity_mps2) {
  return max_norm(lean_curve(segment, gravity_mps2));
}

double max_speed_mps(const PlanarSegment& segment, const FlatConstants& k) { return max_norm(velocity_curve(segment, k)); }

}  // namespace flatnav
