#include "flatnav/primitives/planar_extrema.hpp"

#include <algorithm>
#include <cmath>

namespace flatnav {
namespace {

constexpr int kSamples = 48;
constexpr int kNewtonIterations = 12;

double squared_norm(const PlanarPolynomial& p, double s) {
  double ax = p.x[kNumCoefficients - 1], ay = p.y[kNumCoefficients - 1];
  for (int k = kNumCoefficients - 2; k >= 0; --k) ax = ax * s + p.x[k], ay = ay * s + p.y[k];
  return ax * ax + ay * ay;
}

/// f = |p|^2 at s with its first two derivatives (Horner on p, p' and p'' at once).
struct NormJet {
  double f = 0.0, df = 0.0, d2f = 0.0;
};

NormJet squared_norm_jet(const PlanarPolynomial& p, double s) {
  double v[2], d1[2], d2[2];
  const std::array<double, kNumCoefficients>* axes[2] = {&p.x, &p.y};
  for (int a = 0; a < 2; ++a) {
    const std::array<double, kNumCoefficients>& c = *axes[a];
    double value = c[kNumCoefficients - 1], first = 0.0, second = 0.0;
    for (int k = kNumCoefficients - 2; k >= 0; --k) {
      second = second * s + 2.0 * first;
      first = first * s + value;
      value = value * s + c[k];
    }
    v[a] = value, d1[a] = first, d2[a] = second;
  }
  return {v[0] * v[0] + v[1] * v[1], 2.0 * (v[0] * d1[0] + v[1] * d1[1]),
          2.0 * (d1[0] * d1[0] + v[0] * d2[0] + d1[1] * d1[1] + v[1] * d2[1])};
}

/// The maximum of |p|^2 on [lo, hi] around a sampled local maximum at `s`: Newton on the derivative,
/// kept inside the bracket (bisection on the derivative's sign where a step would leave it or the
/// curvature is not negative): a few steps where golden-section search needed thirty. Never below
/// the value at `s`.
double local_maximum(const PlanarPolynomial& p, double lo, double hi, double s) {
  double best = 0.0;
  for (int i = 0; i < kNewtonIterations; ++i) {
    const NormJet j = squared_norm_jet(p, s);
    best = std::max(best, j.f);
    if (j.df > 0.0) {
      lo = s;
    } else {
      hi = s;
    }
    double next = j.d2f < 0.0 ? s - j.df / j.d2f : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const bool converged = std::abs(next - s) < 1e-12;
    s = next;
    if (converged) break;
  }
  return std::max(best, squared_norm(p, s));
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
      best = std::max(best, local_maximum(curve, (i - 1) * step, (i + 1) * step, i * step));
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
