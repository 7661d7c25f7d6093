#pragma once
// The Bernstein basis on [0, 1] for unit-time polynomials: binomial coefficients
// and the change of basis from monomial coefficients. A polynomial's Bernstein
// coefficients bound it on [0, 1] (convex hull) and its first and last are its
// end values: the curve maxima (planar_extrema) and the collision check's speed
// bound (maps) both rest on this.

#include <array>
#include <cstddef>

#include "flatnav/primitives/segment.hpp"

namespace flatnav::detail {

/// The highest degree the binomial table covers: the square of a unit-time nonic.
inline constexpr int kMaxBernsteinDegree = 2 * (kNumCoefficients - 1);

constexpr std::array<std::array<double, kMaxBernsteinDegree + 1>, kMaxBernsteinDegree + 1> binomial_table() {
  std::array<std::array<double, kMaxBernsteinDegree + 1>, kMaxBernsteinDegree + 1> c{};
  for (int n = 0; n <= kMaxBernsteinDegree; ++n) {
    c[n][0] = 1.0;
    for (int k = 1; k <= n; ++k) c[n][k] = c[n - 1][k - 1] + (k < n ? c[n - 1][k] : 0.0);
  }
  return c;
}
inline constexpr auto kBinomialTable = binomial_table();

/// C(n, k) for 0 <= k <= n <= kMaxBernsteinDegree, exact in double.
constexpr double binomial(int n, int k) { return kBinomialTable[n][k]; }

/// Row i: C(i, k) / C(N, k) for k <= i. A variable template, so that the table is built once at
/// compile time rather than copied onto the stack at every call.
template <int N>
inline constexpr auto kToBernstein = [] {
  std::array<std::array<double, N + 1>, N + 1> r{};
  for (int i = 0; i <= N; ++i) {
    for (int k = 0; k <= i; ++k) r[i][k] = binomial(i, k) / binomial(N, k);
  }
  return r;
}();

/// The degree-N Bernstein coefficients of sum_k a_k s^k, whose a_k above N are zero:
/// b_i = sum over k <= i of C(i, k) / C(N, k) a_k.
template <int N, std::size_t M>
constexpr std::array<double, N + 1> to_bernstein(const std::array<double, M>& monomial) {
  static_assert(N >= 0 && N < static_cast<int>(M) && N <= kMaxBernsteinDegree);
  std::array<double, N + 1> b{};
  for (int i = 0; i <= N; ++i) {
    double sum = 0.0;  // in a register: adding into b[i] chains each load on the store before it
    for (int k = 0; k <= i; ++k) sum += kToBernstein<N>[i][k] * monomial[k];
    b[i] = sum;
  }
  return b;
}

}  // namespace flatnav::detail
