#include "flatnav/primitives/planar_extrema.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "flatnav/primitives/detail/bernstein.hpp"

namespace flatnav {
namespace {

constexpr int kNewtonIterations = 30;
constexpr int kMaxDepth = 40;  // halvings: pieces 1e-12 wide
// The width of a piece kMaxDepth halvings deep (exact: halving [0, 1] rounds nothing).
constexpr double kMinWidth = 1.0 / double(1LL << kMaxDepth);
// A piece whose bound passes the best value found by less than this share of it is not worth
// splitting: the answer is then at most this much low, far below any use of it.
constexpr double kRelativeSlack = 1e-13;
// Rounding in the coefficients of |p|^2, as a share of their largest on [0, 1].
constexpr double kCoefficientNoise = 1e-14;

/// f = |p|^2 at s with its first two derivatives (Horner on p, p' and p'' at once).
struct NormJet {
  double f = 0.0, df = 0.0, d2f = 0.0;
};

/// The curve's degree N, a template parameter throughout, so that every loop below has a fixed
/// length and the pieces' coefficients can live in registers.
template <int N>
NormJet squared_norm_jet(const PlanarPolynomial& p, double s) {
  double v[2], d1[2], d2[2];
  const std::array<double, kNumCoefficients>* axes[2] = {&p.x, &p.y};
  for (int a = 0; a < 2; ++a) {
    const std::array<double, kNumCoefficients>& c = *axes[a];
    double value = c[N], first = 0.0, second = 0.0;
    for (int k = N - 1; k >= 0; --k) {
      second = second * s + 2.0 * first;
      first = first * s + value;
      value = value * s + c[k];
    }
    v[a] = value, d1[a] = first, d2[a] = second;
  }
  return {v[0] * v[0] + v[1] * v[1], 2.0 * (v[0] * d1[0] + v[1] * d1[1]),
          2.0 * (d1[0] * d1[0] + v[0] * d2[0] + d1[1] * d1[1] + v[1] * d2[1])};
}

/// The maximum of |p|^2 on [lo, hi], where its derivative has one simple root, from + to -: Newton
/// on the derivative from `s`, kept inside the bracket (bisection on the derivative's sign where a
/// step would leave it or the curvature is not negative). Never below the value at any point it
/// visits. A shoulder (a near-double root of f' below the peak) would stall it; Descartes' rule
/// counts roots with their multiplicity, so a piece holding one shows three sign changes and is
/// halved instead.
template <int N>
double local_maximum(const PlanarPolynomial& p, double lo, double hi, double s) {
  double best = 0.0;
  for (int i = 0; i < kNewtonIterations; ++i) {
    const NormJet j = squared_norm_jet<N>(p, s);
    best = std::max(best, j.f);
    if (j.df > 0.0) {
      lo = s;
    } else {
      hi = s;
    }
    // Near the peak f is a parabola: a Newton step would gain df^2 / (2 |d2f|). Below 1e-15 of f,
    // the value in hand is the maximum.
    if (j.d2f < 0.0 && j.df * j.df <= -2e-15 * j.d2f * j.f) return best;
    double next = j.d2f < 0.0 ? s - j.df / j.d2f : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    s = next;
    if (hi - lo < 1e-13) break;
  }
  return std::max(best, squared_norm_jet<N>(p, s).f);
}

/// |p|^2 on [lo, hi] in the Bernstein basis of degree D = 2N: f(s) = sum_k b_k B_k((s - lo) / (hi - lo)).
/// The b_k bound f on the piece (convex hull), b_0 and b_D are its end values, and the signs of
/// their differences bound how often f' changes sign there (Descartes' rule in this basis).
template <int D>
struct BernsteinPiece {
  // Left uninitialized: the search's stack of pieces is not cleared on every call.
  std::array<double, D + 1> b;
  double lo, hi;
};

/// 1 / C(D, m): a variable template, built at compile time (a constexpr local would be copied onto
/// the stack at every call).
template <int D>
constexpr auto kInverseBinomials = [] {
  std::array<double, D + 1> c{};
  for (int m = 0; m <= D; ++m) c[m] = 1.0 / detail::binomial(D, m);
  return c;
}();

/// |p|^2 on [0, 1] in the Bernstein basis of degree 2N: each axis goes to degree N's basis, where
/// B_i B_j = C(N, i) C(N, j) / C(2N, i + j) B_{i+j}.
template <int N>
BernsteinPiece<2 * N> squared_norm_on_unit_interval(const PlanarPolynomial& p) {
  std::array<double, N + 1> bx = detail::to_bernstein<N>(p.x), by = detail::to_bernstein<N>(p.y);
  for (int i = 0; i <= N; ++i)
    bx[i] *= detail::binomial(N, i), by[i] *= detail::binomial(N, i);  // the product's weights
  BernsteinPiece<2 * N> piece;
  piece.lo = 0.0, piece.hi = 1.0;
  // Each coefficient summed in a register: accumulating in place chains loads on stores.
  for (int m = 0; m <= 2 * N; ++m) {
    double sum = 0.0;
    for (int i = std::max(0, m - N); 2 * i < m; ++i) sum += bx[i] * bx[m - i] + by[i] * by[m - i];
    sum *= 2.0;
    if (m % 2 == 0) sum += bx[m / 2] * bx[m / 2] + by[m / 2] * by[m / 2];
    piece.b[m] = sum * kInverseBinomials<2 * N>[m];
  }
  return piece;
}

/// de Casteljau at the middle: `piece` becomes its left half, and the right half is returned.
template <int D>
BernsteinPiece<D> split_in_half(BernsteinPiece<D>& piece) {
  std::array<double, D + 1> work = piece.b;
  BernsteinPiece<D> right;
  right.hi = piece.hi, right.lo = piece.hi = 0.5 * (piece.lo + piece.hi);
  right.b[D] = work[D];
  // Unrolled completely, `work` stays in registers: in a loop, the vector stores of one level and
  // the shifted loads of the next defeat store forwarding, and the split costs three times as much.
#pragma GCC unroll 20
  for (int level = 1; level <= D; ++level) {
#pragma GCC unroll 20
    for (int k = 0; k <= D - level; ++k) work[k] = 0.5 * (work[k] + work[k + 1]);
    piece.b[level] = work[0];
    right.b[D - level] = work[D - level];
  }
  return right;
}

/// How f behaves on a piece, read from the signs of its coefficients' differences. Differences
/// within `noise` count as zero: where the robot is at rest, f has a high-order zero, and the
/// rounding in coefficients that should be 0 would otherwise read as wiggles to split on.
enum class Shape { kMonotone, kOnePeak, kOneDip, kUnknown };

template <int D>
Shape shape_of(const BernsteinPiece<D>& piece, double noise) {
  int changes = 0, sign = 0, first = 0;
  for (int k = 0; k < D; ++k) {
    const double d = piece.b[k + 1] - piece.b[k];
    const int s = (d > noise) - (d < -noise);
    if (s == 0) continue;
    if (sign == 0) first = s;
    if (sign != 0 && s != sign) ++changes;
    sign = s;
  }
  if (changes == 0) return Shape::kMonotone;
  if (changes == 1) return first > 0 ? Shape::kOnePeak : Shape::kOneDip;
  return Shape::kUnknown;
}

/// Whether shape_of() counted some non-zero difference as zero. A pass of its own, run only for the
/// pieces about to be dropped, so that shape_of() stays lean for every piece.
template <int D>
bool hides_differences(const BernsteinPiece<D>& piece, double noise) {
  for (int k = 0; k < D; ++k) {
    const double d = piece.b[k + 1] - piece.b[k];
    if (d != 0.0 && std::abs(d) <= noise) return true;
  }
  return false;
}

/// max |p|^2 on [0, 1] for a curve of degree N. Branch and bound on Bernstein pieces: a piece whose
/// hull stays below the best value found is done; so is one where f is monotone (its ends are values
/// already counted) or has one dip; one peak is refined by Newton; anything else is halved.
/// Depth-first, so the stack stays short.
template <int N>
double max_squared_norm(const PlanarPolynomial& curve) {
  constexpr int D = 2 * N;
  std::array<BernsteinPiece<D>, kMaxDepth + 2> stack;
  int size = 0;
  stack[size++] = squared_norm_on_unit_interval<N>(curve);
  // The end value |p(1)|^2 sums every coefficient: a NaN anywhere is there, and would drop out of
  // the comparisons below.
  if (std::isnan(stack[0].b[D])) return stack[0].b[D];
  double best = std::max(stack[0].b[0], stack[0].b[D]);
  const double noise = kCoefficientNoise * *std::max_element(stack[0].b.begin(), stack[0].b.end());
  while (size > 0) {
    BernsteinPiece<D> piece = stack[--size];
    const auto top = std::max_element(piece.b.begin(), piece.b.end());
    const double bound = *top;
    if (bound <= best * (1.0 + kRelativeSlack)) continue;
    const Shape shape = shape_of(piece, noise);
    if (shape == Shape::kMonotone || shape == Shape::kOneDip) {
      // The maximum is at an end, already counted, unless the hidden differences rose above it: by
      // at most their sum, so the answer errs high, never low.
      if (hides_differences(piece, noise)) {
        best = std::max(best, std::min(bound, std::max(piece.b[0], piece.b[D]) + D * noise));
      }
      continue;
    }
    if (shape == Shape::kOnePeak) {
      const double start = piece.lo + (piece.hi - piece.lo) * double(top - piece.b.begin()) / D;
      best = std::max(best, local_maximum<N>(curve, piece.lo, piece.hi, start));
      continue;
    }
    if (piece.hi - piece.lo <= kMinWidth) {  // a piece 1e-12 wide: its bound is its value
      best = std::max(best, bound);
      continue;
    }
    stack[size + 1] = split_in_half(piece);
    stack[size] = piece;
    best = std::max(best, piece.b[D]);  // the value at the middle
    size += 2;
  }
  return best;
}

/// The degree of the curve: its highest non-zero coefficient in either axis (0 for a constant).
int curve_degree(const PlanarPolynomial& p) {
  int degree = kNumCoefficients - 1;
  while (degree > 0 && p.x[degree] == 0.0 && p.y[degree] == 0.0) --degree;
  return degree;
}

template <int... N>
double max_squared_norm_of_degree(const PlanarPolynomial& curve, int degree, std::integer_sequence<int, N...>) {
  double result = 0.0;
  (void)((degree == N ? (result = max_squared_norm<N>(curve), true) : false) || ...);
  return result;
}

/// Coefficients of weight * d^order/ds^order of the unit-time polynomial, added to `out`.
void add_derivative(const Coefficients& c, int order, double weight, std::array<double, kNumCoefficients>& out) {
  for (int k = order; k < kNumCoefficients; ++k) out[k - order] += weight * falling_factorial(k, order) * c[k];
}

}  // namespace

double max_norm(const PlanarPolynomial& curve) {
  const int degree = curve_degree(curve);
  if (degree == 0) return std::hypot(curve.x[0], curve.y[0]);
  return std::sqrt(max_squared_norm_of_degree(curve, degree, std::make_integer_sequence<int, kNumCoefficients>{}));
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

double max_speed_mps(const PlanarSegment& segment, const FlatConstants& k) {
  return max_norm(velocity_curve(segment, k));
}

}  // namespace flatnav
