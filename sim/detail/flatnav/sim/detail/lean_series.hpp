#pragma once
// The lean's sine and cosine for the plant (sim/src/dynamics.cpp), both axes at
// once: Taylor series in phi^2, evaluated by Estrin's scheme. Internal to sim;
// a header of its own so that tests can hold the series to the library's sin
// and cos.

#include <Eigen/Core>
#include <array>
#include <cmath>

namespace flatnav::detail {

/// A quantity of both axes: (x, y).
using LeanPair = Eigen::Array2d;

/// sum over i of a[i] x^i by Estrin's scheme: pairs of terms first, then pairs of pairs with x^2,
/// x^4, ...: the multiplications of a level are independent, so their latencies overlap, where
/// Horner's rule chains every one of them (the model is latency-bound, not throughput-bound).
template <int Degree>
[[gnu::always_inline]] inline LeanPair estrin(const LeanPair& x, const std::array<double, Degree + 1>& a) {
  std::array<LeanPair, (Degree + 2) / 2> terms;
  int n = Degree + 1;
  for (int i = 0; i < n; i += 2)
    terms[i / 2] = i + 1 < n ? LeanPair(a[i] + a[i + 1] * x) : LeanPair(LeanPair::Constant(a[i]));
  LeanPair power = x * x;
  for (n = (n + 1) / 2; n > 1; n = (n + 1) / 2, power = power * power) {
    for (int i = 0; i < n; i += 2) terms[i / 2] = i + 1 < n ? LeanPair(terms[i] + terms[i + 1] * power) : terms[i];
  }
  return terms[0];
}

/// The Taylor coefficients of sin(phi) / phi and cos(phi) as polynomials in phi^2, to degree D.
template <int D>
constexpr std::array<double, D + 1> series(bool sine) {
  std::array<double, D + 1> a{};
  double factorial = 1.0;  // (2n + 1)! or (2n)!
  for (int n = 0, k = 1; n <= D; ++n) {
    a[n] = (n % 2 ? -1.0 : 1.0) / factorial;
    for (int step = 0; step < 2; ++step, ++k) factorial *= sine ? k + 1 : k;
  }
  return a;
}

/// sin and cos of the leans from their series, correct to double precision: degree 5 in phi^2 up to
/// 0.15 rad (normal driving), 6 up to 0.35 (the robot has fallen at 0.35), 8 up to 0.8; the library
/// beyond. Several times cheaper than the library calls the RK4 stages would otherwise make 32 times
/// a control step.
[[gnu::always_inline]] inline void lean_sin_cos(const LeanPair& phi, LeanPair& sn, LeanPair& cs) {
  const double largest_rad = phi.abs().maxCoeff();
  if (largest_rad > 0.8) {
    sn = phi.sin(), cs = phi.cos();
    return;
  }
  const LeanPair p2 = phi * phi;
  if (largest_rad <= 0.15) {
    static constexpr auto kSin = series<5>(true), kCos = series<5>(false);
    sn = phi * estrin<5>(p2, kSin), cs = estrin<5>(p2, kCos);
  } else if (largest_rad <= 0.35) {
    static constexpr auto kSin = series<6>(true), kCos = series<6>(false);
    sn = phi * estrin<6>(p2, kSin), cs = estrin<6>(p2, kCos);
  } else {
    static constexpr auto kSin = series<8>(true), kCos = series<8>(false);
    sn = phi * estrin<8>(p2, kSin), cs = estrin<8>(p2, kCos);
  }
}

}  // namespace flatnav::detail
