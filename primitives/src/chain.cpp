#include "flatnav/primitives/chain.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>

#include "qp_tables.hpp"

namespace flatnav {
namespace {

constexpr int kJet = 5;
constexpr double kPivotTolerance = 1e-14;

using Vec5 = Eigen::Matrix<double, kJet, 1>;
using Mat5 = Eigen::Matrix<double, kJet, kJet>;
using Mat10 = Eigen::Matrix<double, 2 * kJet, 2 * kJet>;
/// Both axes side by side: column 0 is x, column 1 is y. Row-major, so that a row is the pair that
/// every operation of the solve takes on both axes at once.
using Mat52 = Eigen::Matrix<double, kJet, 2, Eigen::RowMajor>;

/// i! / (i - k)! for i < 10, k < 5: the factor the k-th derivative brings to s^i.
constexpr auto kFalling = [] {
  std::array<std::array<double, kJet>, kNumCoefficients> table{};
  for (int i = 0; i < kNumCoefficients; ++i)
    for (int k = 0; k < kJet; ++k) table[i][k] = falling_factorial(i, k);
  return table;
}();

constexpr Quantity kKeyframeQuantities[kJet] = {Quantity::kPosition, Quantity::kVelocity, Quantity::kLean,
                                                Quantity::kLeanRate, Quantity::kLeanAccel};

/// The nonic as the Hermite interpolant of its end jets on unit time, c = inverse * [u0; u1], and
/// its crackle c' H c = [u0; u1]' cost [u0; u1]: the QP's constant tables (qp_tables.hpp).
struct Hermite {
  Eigen::Map<const Mat10, Eigen::Aligned16> inverse{qp_tables::kTables.hermite_inverse.data()};
  Eigen::Map<const Mat10, Eigen::Aligned16> cost{qp_tables::kTables.hermite_cost.data()};
};

Hermite hermite() { return {}; }

/// The cost blocks of one segment in scaled jets u[k] = q[k] tau^k, times tau^9:
/// cost = [u0; u1]' [a00 a01; a01' a11] [u0; u1].
struct SegmentBlocks {
  Mat5 a00, a01, a11;
};

/// d/d(ratio) of the jets' cost blocks, whose entries carry ratio^(i + j - 9) G(i, j).
SegmentBlocks segment_blocks_derivative(double duration_over_tau) {
  const auto g = hermite().cost;
  double power[2 * kJet - 1];  // ratio^(p - 10) for p = i + j = 0..8
  power[2 * kJet - 2] = std::pow(duration_over_tau, -2);
  for (int p = 2 * kJet - 3; p >= 0; --p) power[p] = power[p + 1] / duration_over_tau;
  SegmentBlocks b;
  for (int i = 0; i < kJet; ++i) {
    for (int j = 0; j < kJet; ++j) {
      const int order = i + j - 9;
      const double scale = order * power[i + j];
      b.a00(i, j) = scale * g(i, j);
      b.a01(i, j) = scale * g(i, kJet + j);
      b.a11(i, j) = scale * g(kJet + i, kJet + j);
    }
  }
  return b;
}

/// The chain's unknowns at a keyframe, per axis, are its five named quantities, each scaled (by tau to
/// its jet order, and to weigh 1 in that jet): v_q = y_q tau^q m_q. A keyframe condition then fixes one
/// coordinate, so a condition pattern is a mask, and the constrained problem needs no null-space basis
/// (nor can a keyframe contradict itself). The scaled jets are u = M v (u_k = S^(k) tau^k). M is
/// sparse (position mixes S with S'', velocity S' with S'''), so it is applied through its nonzeros.
class QuantityMap {
 public:
  QuantityMap() = default;
  explicit QuantityMap(const FlatConstants& k) : weights_(quantity_weights(k)) {
    // Back substitution keeps the structural zeros exact; a general inverse would blur them.
    const bool upper = weights_.isUpperTriangular(0.0);
    const Mat5 inverse = upper ? Mat5(weights_.triangularView<Eigen::Upper>().solve(Mat5::Identity()))
                               : Mat5(weights_.fullPivLu().inverse());
    // Each quantity is scaled so that it enters its own jet order with weight 1: M is then the identity
    // plus small mixing terms, and the cost keeps the balance that tau gives the jets.
    for (int col = 0; col < kJet; ++col) {
      own_[col] = inverse(col, col) != 0.0 ? inverse(col, col) : 1.0;
      for (int row = 0; row < kJet; ++row) {
        if (inverse(row, col) != 0.0) entries_[count_++] = {row, col, inverse(row, col) / own_[col], 0.0};
      }
    }
    build_cost_terms();
    set_tau(1.0);
  }

  [[nodiscard]] bool built_for(const FlatConstants& k) const { return count_ > 0 && quantity_weights(k) == weights_; }

  /// Row q: quantity q's weights on the physical jet (jet_weights()).
  [[nodiscard]] const Mat5& weights() const { return weights_; }

  /// M at the chain's time scale: M(row, col) = M_1(row, col) tau^(row - col).
  void set_tau(double tau) {
    for (int e = 0; e < count_; ++e)
      entries_[e].value = entries_[e].unit_value * std::pow(tau, entries_[e].row - entries_[e].col);
    for (int q = 0; q < kJet; ++q) scale_[q] = std::pow(tau, q) * own_[q];
  }

  /// The unknown that stands for `value` of quantity q.
  [[nodiscard]] double scaled(int q, double value) const { return value * scale_[q]; }

  /// u = M v, both axes.
  [[nodiscard]] Mat52 to_jet(const Mat52& v) const {
    Mat52 u = Mat52::Zero();
    for (int e = 0; e < count_; ++e) u.row(entries_[e].row) += entries_[e].value * v.row(entries_[e].col);
    return u;
  }

  /// M' g, both axes: a gradient with respect to the jets as one with respect to the quantities.
  [[nodiscard]] Mat52 to_quantity_gradient(const Mat52& g) const {
    Mat52 out = Mat52::Zero();
    for (int e = 0; e < count_; ++e) out.row(entries_[e].col) += entries_[e].value * g.row(entries_[e].row);
    return out;
  }

  /// The cost blocks M' a M of one segment in the quantities (ratio = duration / tau). In the jets,
  /// entry (i, j) of a block carries ratio^(i + j - 9); M's entries carry tau^(row - col). So each
  /// entry is ratio^(i + j - 9) times a polynomial in the duration whose matrices were built once, in
  /// long double: a few multiply-adds per entry, and no rounding of a product at run time.
  /// Written in place: a00 added to `start` (which holds the previous segment's end block), a01 to
  /// `coupling` and a11 to `end`, both overwritten.
  void add_segment_blocks(double ratio, double duration_s, Mat5& start, Mat5& coupling, Mat5& end) const {
    Vec5 power;
    power(0) = 1.0;
    for (int i = 1; i < kJet; ++i) power(i) = power(i - 1) * ratio;
    const double r4 = power(4);
    const Mat5 entry_scale = (1.0 / (r4 * r4 * ratio)) * (power * power.transpose());
    // term_count_ >= 1: the map's diagonal entries always give the order-0 term.
    std::array<double, kMaxCostTerms> weight;
    for (int t = 0; t < term_count_; ++t) weight[t] = integer_power(duration_s, terms_[t].order);
    Mat5 a00 = weight[0] * terms_[0].blocks.a00;
    coupling = weight[0] * terms_[0].blocks.a01;
    end = weight[0] * terms_[0].blocks.a11;
    for (int t = 1; t < term_count_; ++t) {
      a00 += weight[t] * terms_[t].blocks.a00;
      coupling += weight[t] * terms_[t].blocks.a01;
      end += weight[t] * terms_[t].blocks.a11;
    }
    start += a00.cwiseProduct(entry_scale);
    coupling = coupling.cwiseProduct(entry_scale);
    end = end.cwiseProduct(entry_scale);
  }

 private:
  static Mat5 quantity_weights(const FlatConstants& k) {
    Mat5 weights;  // quantity = weights * physical jet
    for (int q = 0; q < kJet; ++q) {
      const FlatJet w = jet_weights(k, kKeyframeQuantities[q]);
      for (int j = 0; j < kJet; ++j) weights(q, j) = w[j];
    }
    return weights;
  }

  static double integer_power(double base, int exponent) {
    double result = 1.0;
    const double factor = exponent < 0 ? 1.0 / base : base;
    for (int i = 0; i < std::abs(exponent); ++i) result *= factor;
    return result;
  }

  /// H_e = sum over entry pairs whose tau offsets add to e of M_1(k, i) G(k, l) M_1(l, j), per block.
  void build_cost_terms() {
    using Mat5L = Eigen::Matrix<long double, kJet, kJet>;
    constexpr int kOffsets = 4 * (kJet - 1) + 1;  // e from -2 (kJet - 1) to 2 (kJet - 1)
    std::array<std::array<Mat5L, 3>, kOffsets> h;
    std::array<bool, kOffsets> present{};
    for (auto& blocks : h)
      for (Mat5L& b : blocks) b.setZero();
    const auto g = hermite().cost;
    for (int p = 0; p < count_; ++p) {
      for (int q = 0; q < count_; ++q) {
        const Entry &left = entries_[p], &right = entries_[q];  // (k, i) and (l, j)
        const int offset = (left.row - left.col) + (right.row - right.col) + 2 * (kJet - 1);
        const long double weight = static_cast<long double>(left.unit_value) * right.unit_value;
        present[offset] = true;
        h[offset][0](left.col, right.col) += weight * g(left.row, right.row);
        h[offset][1](left.col, right.col) += weight * g(left.row, kJet + right.row);
        h[offset][2](left.col, right.col) += weight * g(kJet + left.row, kJet + right.row);
      }
    }
    for (int offset = 0; offset < kOffsets; ++offset) {
      if (!present[offset]) continue;
      terms_[term_count_++] = {offset - 2 * (kJet - 1),
                               {h[offset][0].cast<double>(), h[offset][1].cast<double>(), h[offset][2].cast<double>()}};
    }
  }

  struct Entry {
    int row = 0, col = 0;
    double unit_value = 0.0;  // at tau = 1
    double value = 0.0;       // at the current tau
  };
  struct CostTerm {
    int order = 0;  // the power of the duration
    SegmentBlocks blocks;
  };
  Mat5 weights_ = Mat5::Zero();
  std::array<Entry, kJet * kJet> entries_{};
  int count_ = 0;
  std::array<double, kJet> own_{}, scale_{};
  static constexpr int kMaxCostTerms = 4 * (kJet - 1) + 1;
  std::array<CostTerm, kMaxCostTerms> terms_{};
  int term_count_ = 0;
};

/// Block-tridiagonal LDL' of the cost restricted to the free quantities: K = L D L', L with unit
/// lower diagonal blocks L_j and sub-diagonal blocks X_j = W_j' D_{j-1}^-1 (W_j = L_{j-1}^-1 K_{j-1,j}).
/// Each block holds only its keyframe's free quantities (the top-left count x count of the 5 x 5
/// storage): a keyframe through a position has four, an end at rest none, and the cubic work shrinks
/// with them. The kernels take the counts as template arguments, so that their loops unroll.
///
/// The sweeps of a solve run from keyframe to keyframe, each waiting on the last, so the factor
/// also keeps P_j = L_j^-1 X_j and Q_j = L_j^-T X_{j+1}': what a sweep must wait for is then one
/// small product a keyframe, and the triangular solves within a keyframe run beside it. LDL', not
/// Cholesky, for the same reason: the factorization's chain then holds one division a pivot and no
/// square root.
class ReducedFactor {
 public:
  /// Starts a factorization of keyframes that fix these quantities (bit q: quantity q; this axis's).
  void begin(std::span<const int> fixed_bits) {
    const std::size_t n = fixed_bits.size();
    blocks_.resize(n);
    p_.resize(n);
    index_.resize(n);
    count_.resize(n);
    for (std::size_t j = 0; j < n; ++j) {
      count_[j] = 0;
      for (int q = 0; q < kJet; ++q) {
        if (!((fixed_bits[j] >> q) & 1)) index_[j][count_[j]++] = q;
      }
    }
    carried_.setZero();
    xt_.setZero();
  }

  /// Factors keyframe j, whose cost block (in the quantities) is `diagonal` and whose block with
  /// keyframe j + 1 is `coupling` (null at the last keyframe). Keyframes come in order. False when the
  /// reduced block is not positive definite, or a pivot vanished.
  bool factor_keyframe(std::size_t j, const Mat5& diagonal, const Mat5* coupling) {
    const int previous = j > 0 ? count_[j - 1] : 0, next = coupling ? count_[j + 1] : 0;
    return dispatch(count_[j], [&](auto size) {
      constexpr int kSize = decltype(size)::value;
      if (!pivot_block<kSize>(j, diagonal, carried_)) return false;
      dispatch(previous, [&](auto e) { return left_block<kSize, decltype(e)::value>(j, xt_); });
      if (coupling)
        dispatch(next, [&](auto g) { return right_block<kSize, decltype(g)::value>(j, *coupling, carried_, xt_); });
      return true;
    });
  }

  /// The forward sweep at keyframe j, once it is factored: L a = N' g, g_j the gradient there
  /// (which may be z[j]). z[j] holds a_j at the free quantities, compacted to its top rows.
  void forward(std::size_t j, const Mat52& g_j, std::vector<Mat52>& z) {
    dispatch(count_[j], [&](auto size) {
      forward_block<decltype(size)::value>(j, g_j, z);
      return true;
    });
  }

  /// The backward sweep, after every keyframe's forward one: z[j] the solution at keyframe j, zero
  /// at the fixed quantities. Over keyframes [first, last) only, from the last down, when given
  /// (z[last] must then be zero).
  void backward(std::vector<Mat52>& z, std::size_t first = 0, std::size_t last = SIZE_MAX) {
    for (std::size_t j = std::min(last, z.size()); j-- > first;) {
      dispatch(count_[j], [&](auto size) {
        backward_block<decltype(size)::value>(j, z);
        return true;
      });
    }
  }

  /// In place: from a gradient g in the quantities per keyframe, z with K z = N' g, zero at the fixed
  /// quantities. Both columns are solved with this axis's factor. Truncated to keyframes
  /// [down_to, last) (z zero outside them, and z[last] zero), with g zero before `first`: forward
  /// from `first` (where the right-hand side starts) to `last`, backward from `last` down to
  /// `down_to`. The whole chain is first = down_to = 0, last = z.size().
  void solve_window(std::vector<Mat52>& z, std::size_t first, std::size_t last, std::size_t down_to) {
    for (std::size_t j = first; j < last; ++j) forward(j, z[j], z);
    backward(z, down_to, last);
  }

 private:
  /// What the backward sweep reads, together. (P_j, which only the forward sweep reads, is kept
  /// apart: the backward sweep at 10,000 segments runs from memory, and reads every byte of this.)
  struct Block {
    Mat5 l;  // unit lower below the diagonal; on it, D_j^-1 (the unit diagonal is implied)
    Mat5 q;  // Q_j = L_j^-T X_{j+1}': count_j x count_{j+1}
  };

  /// Calls f with the count as a compile-time constant.
  template <typename F>
  static bool dispatch(int count, F&& f) {
    switch (count) {
      case 0: return f(std::integral_constant<int, 0>{});
      case 1: return f(std::integral_constant<int, 1>{});
      case 2: return f(std::integral_constant<int, 2>{});
      case 3: return f(std::integral_constant<int, 3>{});
      case 4: return f(std::integral_constant<int, 4>{});
      default: return f(std::integral_constant<int, 5>{});
    }
  }

  /// Keyframe j's pivot block, less what the previous keyframes carried, as L_j D_j L_j'. False when
  /// it is not positive definite, or a pivot vanished.
  template <int F>
  bool pivot_block(std::size_t j, const Mat5& diagonal, const Mat5& carried) {
    const std::array<int, kJet>& idx = index_[j];
    Block& b = blocks_[j];
    Mat5 ld;  // L D, below the diagonal
    for (int c = 0; c < F; ++c) {
      double d = diagonal(idx[c], idx[c]) - carried(c, c);
      for (int k = 0; k < c; ++k) d -= b.l(c, k) * ld(c, k);
      // A pivot that elimination reduced to nothing (relative to its own cost) is a free direction.
      if (!(d > kPivotTolerance * diagonal(idx[c], idx[c]))) return false;
      b.l(c, c) = 1.0 / d;
      for (int r = c + 1; r < F; ++r) {
        double sum = diagonal(idx[r], idx[c]) - carried(r, c);
        for (int k = 0; k < c; ++k) sum -= b.l(r, k) * ld(c, k);
        ld(r, c) = sum;
        b.l(r, c) = sum * b.l(c, c);
      }
    }
    return true;
  }

  /// x = L_j^-1 x in place on the leading F rows of its first Columns columns (unit diagonal).
  template <int F, int Columns>
  static void unit_lower_solve(const Mat5& l, Mat5& x) {
    for (int col = 0; col < Columns; ++col)
      for (int i = 1; i < F; ++i)
        for (int k = 0; k < i; ++k) x(i, col) -= l(i, k) * x(k, col);
  }

  /// x = L_j^-T x in place on the leading F rows of G columns.
  template <int F, int Columns>
  static void unit_upper_solve(const Mat5& l, Mat5& x) {
    for (int col = 0; col < Columns; ++col)
      for (int i = F - 2; i >= 0; --i)
        for (int k = i + 1; k < F; ++k) x(i, col) -= l(k, i) * x(k, col);
  }

  /// P_j = L_j^-1 X_j (F x E), X_j = xt', xt from the previous keyframe.
  template <int F, int E>
  bool left_block(std::size_t j, const Mat5& xt) {
    Block& b = blocks_[j];
    for (int a = 0; a < F; ++a)
      for (int e = 0; e < E; ++e) p_[j](a, e) = xt(e, a);
    unit_lower_solve<F, E>(b.l, p_[j]);
    return true;
  }

  /// W_{j+1} = L_j^-1 K_{j,j+1} (F x G); xt = D_j^-1 W_{j+1} = X_{j+1}'; Q_j = L_j^-T xt; and what is
  /// carried on to keyframe j + 1, W' D_j^-1 W.
  template <int F, int G>
  bool right_block(std::size_t j, const Mat5& coupling, Mat5& carried, Mat5& xt) {
    const std::array<int, kJet>&idx = index_[j], &next = index_[j + 1];
    Block& b = blocks_[j];
    Mat5 w;
    for (int a = 0; a < F; ++a)
      for (int g = 0; g < G; ++g) w(a, g) = coupling(idx[a], next[g]);
    unit_lower_solve<F, G>(b.l, w);
    for (int a = 0; a < F; ++a)
      for (int g = 0; g < G; ++g) xt(a, g) = w(a, g) * b.l(a, a);
    for (int r = 0; r < G; ++r) {
      for (int c = 0; c <= r; ++c) {
        double sum = 0.0;
        for (int a = 0; a < F; ++a) sum += w(a, r) * xt(a, c);
        carried(r, c) = sum;
      }
    }
    b.q = xt;
    unit_upper_solve<F, G>(b.l, b.q);
    return true;
  }

  /// Forward sweep at keyframe j: a_j = L_j^-1 g_j - P_j a_{j-1}, from the free rows of g_j.
  template <int F>
  void forward_block(std::size_t j, const Mat52& g_j, std::vector<Mat52>& z) {
    const Block& b = blocks_[j];
    Mat52 a;
    for (int i = 0; i < F; ++i) a.row(i) = g_j.row(index_[j][i]);
    for (int i = 1; i < F; ++i)
      for (int k = 0; k < i; ++k) a.row(i) -= b.l(i, k) * a.row(k);
    if (j > 0) {
      const Mat52& before = z[j - 1];
      const int e = count_[j - 1];
      for (int i = 0; i < F; ++i)
        for (int k = 0; k < e; ++k) a.row(i) -= p_[j](i, k) * before.row(k);
    }
    for (int i = 0; i < F; ++i) z[j].row(i) = a.row(i);
  }

  /// Backward sweep at keyframe j: z_j = L_j^-T D_j^-1 a_j - Q_j z_{j+1}, scattered into z[j].
  template <int F>
  void backward_block(std::size_t j, std::vector<Mat52>& z) {
    const Block& b = blocks_[j];
    Mat52 y = z[j];
    for (int i = 0; i < F; ++i) y.row(i) *= b.l(i, i);
    for (int i = F - 2; i >= 0; --i)
      for (int k = i + 1; k < F; ++k) y.row(i) -= b.l(k, i) * y.row(k);
    if (j + 1 < z.size()) {
      const Mat52& after = z[j + 1];  // scattered already
      const std::array<int, kJet>& next = index_[j + 1];
      const int g = count_[j + 1];
      for (int i = 0; i < F; ++i)
        for (int k = 0; k < g; ++k) y.row(i) -= b.q(i, k) * after.row(next[k]);
    }
    z[j].setZero();
    for (int i = 0; i < F; ++i) z[j].row(index_[j][i]) = y.row(i);
  }

  std::vector<Block> blocks_;
  std::vector<Mat5> p_;                       // P_j = L_j^-1 X_j: count_j x count_{j-1}
  std::vector<std::array<int, kJet>> index_;  // the free quantities of each keyframe, ascending
  std::vector<int> count_;
  Mat5 carried_;  // while factoring: W_j' D_{j-1}^-1 W_j from the previous keyframe (lower triangle)
  Mat5 xt_;       // while factoring: D_{j-1}^-1 W_j = X_j'
};

/// Both axes' segments between the scaled jets u0 and u1, computed side by side.
PlanarSegment segment_from_jets(const Mat52& u0, const Mat52& u1, double duration_s, double ratio) {
  using Pair = Eigen::Array2d;
  Pair w[2 * kJet];
  double power = 1.0;
  for (int k = 0; k < kJet; ++k, power *= ratio)
    w[k] = u0.row(k).array() * power, w[kJet + k] = u1.row(k).array() * power;
  const auto inverse = hermite().inverse;
  PlanarSegment s;
  // The start jet alone fixes c_0..c_4 (c_k = S^(k)(0) / k!): only the upper half needs a product.
  double factorial = 1.0;
  for (int i = 0; i < kJet; ++i) {
    const Pair c = w[i] / factorial;
    s.x.coefficients[i] = c(0), s.y.coefficients[i] = c(1);
    factorial *= i + 1;
  }
  for (int i = kJet; i < kNumCoefficients; ++i) {
    Pair c = Pair::Zero();
    for (int j = 0; j < 2 * kJet; ++j) c += inverse(i, j) * w[j];
    s.x.coefficients[i] = c(0), s.y.coefficients[i] = c(1);
  }
  s.x.duration_s = s.y.duration_s = duration_s;
  return s;
}

/// Every fixed quantity of a keyframe, evaluated on the chain that is returned, in its own unit
/// (the map's weights: the sums evaluate() makes, without rebuilding jet_weights() and its divisions
/// at every call): at the start of the
/// segment after it, or at the end of the last segment. A chain that misses its keyframes (durations
/// far too short or long for double precision) is never handed out.
bool meets_keyframe(const QuantityMap& map, const Keyframe& keyframe, const PlanarSegment& segment, bool at_end) {
  constexpr double kTolerance = 1e-6;  // relative
  for (int axis = 0; axis < 2; ++axis) {
    const KeyframeAxis& a = keyframe.axes[axis];
    const std::optional<double>* fields[kJet] = {&a.x_m, &a.v_mps, &a.lean_rad, &a.lean_rate_radps,
                                                 &a.lean_accel_radps2};
    const Segment& axis_segment = axis == 0 ? segment.x : segment.y;
    // A segment's start jet is its first five coefficients: S^(k)(0) = k! c_k / T^k.
    Vec5 jet;
    if (at_end) {
      const FlatJet end = axis_segment.jet(axis_segment.duration_s);
      for (int q = 0; q < kJet; ++q) jet(q) = end[q];
    } else {
      const double inverse_duration = 1.0 / axis_segment.duration_s;
      double inverse_power = 1.0;
      for (int q = 0; q < kJet; ++q, inverse_power *= inverse_duration) {
        jet(q) = kFalling[q][q] * axis_segment.coefficients[q] * inverse_power;
      }
    }
    for (int qi = 0; qi < kJet; ++qi) {
      if (!fields[qi]->has_value()) continue;
      const double want = **fields[qi], got = map.weights().row(qi).dot(jet);
      if (!(std::abs(got - want) <= kTolerance * (1.0 + std::abs(want)))) return false;
    }
  }
  return true;
}

bool all_finite(const Coefficients& c) {
  return std::all_of(c.begin(), c.end(), [](double v) { return std::isfinite(v); });
}

bool valid_durations(std::span<const Keyframe> keyframes, std::span<const double> durations_s) {
  if (keyframes.size() < 2 || durations_s.size() + 1 != keyframes.size()) return false;
  if (!std::isfinite(keyframes.front().t_s)) return false;
  for (double d : durations_s) {
    if (!std::isfinite(d) || d <= 0.0) return false;
  }
  return true;
}

}  // namespace

struct ChainSolver::Workspace {
  double tau = 1.0;
  QuantityMap map;
  std::vector<double> ratio;
  std::vector<int> fixed[2];      // per axis and keyframe: the quantities it fixes (bit q: quantity q)
  std::vector<Mat52> particular;  // the fixed quantities, zero elsewhere
  std::vector<int> fixed_bits;    // per keyframe: the quantities either axis fixes
  ReducedFactor factors[2];
  bool shared_factor = false;
  std::vector<Mat52> jets;     // the optimum's scaled jets u = M v
  std::vector<Mat52> scratch;  // the adjoint in total_duration_derivative
  std::vector<Mat52> y_only;   // the y axis's own solve when the axes fix different quantities
  // segment_functions_jacobian: per segment, M' (dA/d ratio) u at its start and end keyframes; per
  // row, its function's gradient in the jets of its segment's two keyframes and its direct partial.
  std::vector<Mat52> moved_start, moved_end;
  std::vector<std::array<Mat52, 2>> row_jet_gradient;
  std::vector<double> row_direct;

  /// Each keyframe's conditions, per axis, as a mask and the scaled values; kInvalidInput for a NaN.
  SolveStatus set_conditions(std::span<const Keyframe> keyframes);
  /// In place: g becomes K^-1 N' g, per axis with that axis's factor.
  void solve_reduced(std::vector<Mat52>& g) { solve_reduced_window(g, 0, g.size(), 0); }
  /// The same truncated as ReducedFactor::solve_window.
  void solve_reduced_window(std::vector<Mat52>& g, std::size_t first, std::size_t last, std::size_t down_to);
  /// One axis of a function of segment i's coefficients, with partials `dc` there, through the
  /// coefficients c = inverse [u0 r^k; u1 r^k]: adds its gradient in the scaled jets of keyframes i
  /// and i + 1 to column `axis` of at_start and at_end, and returns its partial in the ratio at
  /// fixed jets.
  double add_jet_gradient(std::size_t i, int axis, const Coefficients& dc, Mat52& at_start, Mat52& at_end) const;
  /// The optimum's jets, from its quantities particular + K^-1 N' (-A particular). One pass over the keyframes
  /// forms each segment's cost blocks, the gradient at the fixed values, the factor and the forward
  /// sweep, so that no cost block is stored (the pass is memory-bound at 10,000 segments); then the
  /// backward sweep.
  SolveStatus solve_from_fixed_values(std::span<const double> durations_s);
  /// Keyframe j's share of -A particular: it needs only the columns of the fixed quantities (an
  /// interior keyframe through a position has one).
  [[nodiscard]] Mat52 fixed_values_gradient(std::size_t j, const Mat5& diagonal, const Mat5* before,
                                            const Mat5* after) const;
};

SolveStatus ChainSolver::Workspace::set_conditions(std::span<const Keyframe> keyframes) {
  const std::size_t n = keyframes.size();
  particular.assign(n, Mat52::Zero());
  fixed_bits.assign(n, 0);
  for (int axis = 0; axis < 2; ++axis) {
    fixed[axis].resize(n);
    for (std::size_t j = 0; j < n; ++j) {
      const KeyframeAxis& a = keyframes[j].axes[axis];
      const std::optional<double>* fields[kJet] = {&a.x_m, &a.v_mps, &a.lean_rad, &a.lean_rate_radps,
                                                   &a.lean_accel_radps2};
      int bits = 0;
      for (int q = 0; q < kJet; ++q) {
        if (!fields[q]->has_value()) continue;
        if (!std::isfinite(**fields[q])) return SolveStatus::kInvalidInput;
        bits |= 1 << q;
        particular[j](q, axis) = map.scaled(q, **fields[q]);
      }
      fixed[axis][j] = bits;
      fixed_bits[j] |= bits;
    }
  }
  return SolveStatus::kOk;
}

void ChainSolver::Workspace::solve_reduced_window(std::vector<Mat52>& g, std::size_t first, std::size_t last,
                                                  std::size_t down_to) {
  if (shared_factor) {
    factors[0].solve_window(g, first, last, down_to);
    return;
  }
  y_only.resize(g.size());
  for (std::size_t j = down_to; j <= std::min(last, g.size() - 1); ++j) y_only[j] = g[j];
  factors[0].solve_window(g, first, last, down_to);
  factors[1].solve_window(y_only, first, last, down_to);
  for (std::size_t j = down_to; j < last; ++j) g[j].col(1) = y_only[j].col(1);
}

double ChainSolver::Workspace::add_jet_gradient(std::size_t i, int axis, const Coefficients& dc, Mat52& at_start,
                                                Mat52& at_end) const {
  const auto inverse = hermite().inverse;
  double power[kJet];
  power[0] = 1.0;
  for (int k = 1; k < kJet; ++k) power[k] = power[k - 1] * ratio[i];
  double weights[2 * kJet] = {};  // d/d[u0 r^k; u1 r^k]: dc' inverse, each a sum over c in order
  for (int c = 0; c < kNumCoefficients; ++c)
    for (int j = 0; j < 2 * kJet; ++j) weights[j] += dc[c] * inverse(c, j);
  double d_ratio = 0.0;
  for (int j = 0; j < 2 * kJet; ++j) {
    const int order = j % kJet;
    Mat52& at = j < kJet ? at_start : at_end;
    at(order, axis) += weights[j] * power[order];
    if (order > 0) d_ratio += weights[j] * jets[i + j / kJet](order, axis) * order * power[order - 1];
  }
  return d_ratio;
}

Mat52 ChainSolver::Workspace::fixed_values_gradient(std::size_t j, const Mat5& diagonal, const Mat5* before,
                                                    const Mat5* after) const {
  Mat52 g = Mat52::Zero();
  for (int q = 0; q < kJet; ++q) {
    if ((fixed_bits[j] >> q) & 1) g.noalias() -= diagonal.col(q) * particular[j].row(q);
    if (before && (fixed_bits[j - 1] >> q) & 1) g.noalias() -= before->row(q).transpose() * particular[j - 1].row(q);
    if (after && (fixed_bits[j + 1] >> q) & 1) g.noalias() -= after->col(q) * particular[j + 1].row(q);
  }
  return g;
}

SolveStatus ChainSolver::Workspace::solve_from_fixed_values(std::span<const double> durations_s) {
  const std::size_t segments = durations_s.size(), n = segments + 1;
  const int axes = shared_factor ? 1 : 2;
  for (int axis = 0; axis < axes; ++axis) factors[axis].begin(fixed[axis]);
  ratio.resize(segments);
  jets.resize(n);
  if (!shared_factor) y_only.resize(n);
  // A keyframe's diagonal block is the end block of the segment before it plus the start block of
  // the one after; the coupling blocks of both segments enter its gradient.
  Mat5 diagonal = Mat5::Zero(), next_diagonal, before, after;
  for (std::size_t j = 0; j < n; ++j) {
    const bool last = j == segments;
    if (!last) {
      ratio[j] = durations_s[j] / tau;
      map.add_segment_blocks(ratio[j], durations_s[j], diagonal, after, next_diagonal);
    }
    const Mat52 g = fixed_values_gradient(j, diagonal, j > 0 ? &before : nullptr, last ? nullptr : &after);
    for (int axis = 0; axis < axes; ++axis) {
      if (!factors[axis].factor_keyframe(j, diagonal, last ? nullptr : &after)) return SolveStatus::kUnderdetermined;
      factors[axis].forward(j, g, axis == 0 ? jets : y_only);
    }
    before = after;
    diagonal = next_diagonal;
  }
  factors[0].backward(jets);
  if (!shared_factor) {
    factors[1].backward(y_only);
    for (std::size_t j = 0; j < n; ++j) jets[j].col(1) = y_only[j].col(1);
  }
  // The solve ran in the jets' own storage (one array less to stream through at 10,000 segments).
  for (std::size_t j = 0; j < n; ++j) jets[j] = map.to_jet(particular[j] + jets[j]);
  return SolveStatus::kOk;
}

ChainSolver::ChainSolver() : workspace_(std::make_unique<Workspace>()) {}
ChainSolver::~ChainSolver() = default;
ChainSolver::ChainSolver(ChainSolver&&) noexcept = default;
ChainSolver& ChainSolver::operator=(ChainSolver&&) noexcept = default;

SolveStatus ChainSolver::solve(const FlatConstants& k, std::span<const Keyframe> keyframes,
                               std::span<const double> durations_s, ChainSolution& out) {
  out.status = SolveStatus::kInvalidInput;
  out.cost = 0.0;
  if (!valid_durations(keyframes, durations_s)) return out.status;
  Workspace& w = *workspace_;
  // One time scale for the jets' derivative orders keeps the 5 x 5 blocks balanced.
  double log_sum = 0.0;
  for (double d : durations_s) log_sum += std::log(d);
  w.tau = std::exp(log_sum / durations_s.size());
  if (!w.map.built_for(k)) w.map = QuantityMap(k);
  w.map.set_tau(w.tau);
  out.status = w.set_conditions(keyframes);
  if (out.status != SolveStatus::kOk) return out.status;
  // Both axes usually fix the same quantities: then one factorization serves both.
  w.shared_factor = w.fixed[1] == w.fixed[0];
  // The free quantities from the fixed ones: K z = -N' A p. One solve, without iterative refinement:
  // the LDL' factor keeps the solution within the accuracy the tests require of it against a dense
  // long-double KKT, even where segment durations make the crackle weights 10^9 apart.
  out.status = w.solve_from_fixed_values(durations_s);
  if (out.status != SolveStatus::kOk) return out.status;

  out.chain.start_time_s = keyframes.front().t_s;
  const std::size_t segments = durations_s.size();
  out.chain.segments.resize(segments);
  // Each keyframe is checked as its segment is formed, while both are in cache. Non-finite
  // coefficients anywhere outrank a missed keyframe.
  bool meets = true;
  for (std::size_t i = 0; i < segments; ++i) {
    PlanarSegment& s = out.chain.segments[i];
    s = segment_from_jets(w.jets[i], w.jets[i + 1], durations_s[i], w.ratio[i]);
    if (!all_finite(s.x.coefficients) || !all_finite(s.y.coefficients))
      return out.status = SolveStatus::kUnderdetermined;
    out.cost += planar_crackle_cost(s);
    meets = meets && meets_keyframe(w.map, keyframes[i], s, false);
  }
  meets = meets && meets_keyframe(w.map, keyframes[segments], out.chain.segments.back(), true);
  return out.status = meets ? SolveStatus::kOk : SolveStatus::kIllConditioned;
}

void ChainSolver::total_duration_derivative(const ChainFunctionGradient& partial, std::span<double> out) {
  Workspace& w = *workspace_;
  const std::size_t segments = w.ratio.size(), n = segments + 1;
  for (std::size_t i = 0; i < segments; ++i) out[i] = partial.d_duration_s[i];
  // The jets' gradient, and the ratio's at fixed jets. A function of a few segments (a penalty where
  // the chain passes a limit) leaves the others' zero.
  std::vector<Mat52>& gradient = w.scratch;
  gradient.assign(n, Mat52::Zero());
  bool any = false;
  for (int axis = 0; axis < 2; ++axis) {
    for (std::size_t i = 0; i < segments; ++i) {
      const Coefficients& dc = partial.d_coefficients[i][axis];
      if (std::all_of(dc.begin(), dc.end(), [](double v) { return v == 0.0; })) continue;
      any = true;
      out[i] += w.add_jet_gradient(i, axis, dc, gradient[i], gradient[i + 1]) / w.tau;
    }
  }
  if (!any) return;  // no jet moves the function: the durations act on it directly only
  // The optimum moves with the durations: K dz/dT_i = -N' (dA/dT_i) u. One adjoint solve, K lambda = N' g,
  // gives every duration's share as -(M N lambda)' (dA/dT_i) u.
  for (Mat52& g : gradient) {
    g = w.map.to_quantity_gradient(g);
  }
  w.solve_reduced(gradient);
  for (Mat52& g : gradient) {
    g = w.map.to_jet(g);
  }
  for (std::size_t i = 0; i < segments; ++i) {
    const SegmentBlocks d = segment_blocks_derivative(w.ratio[i]);
    const Mat52 &u0 = w.jets[i], &u1 = w.jets[i + 1];
    const Mat52 at_start = d.a00 * u0 + d.a01 * u1, at_end = d.a01.transpose() * u0 + d.a11 * u1;
    const double moved = gradient[i].cwiseProduct(at_start).sum() + gradient[i + 1].cwiseProduct(at_end).sum();
    out[i] -= moved / w.tau;
  }
}

void ChainSolver::segment_functions_jacobian(std::span<const SegmentFunctionGradient> rows, std::span<double> out,
                                             std::size_t band) {
  Workspace& w = *workspace_;
  const std::size_t segments = w.ratio.size(), n = segments + 1;
  // Duration j moves the jets by dz/dT_j = -M K^-1 N' M' (dA/dT_j) u / tau, whose right-hand side
  // lives at keyframes j and j + 1 only.
  w.moved_start.resize(segments), w.moved_end.resize(segments);
  for (std::size_t i = 0; i < segments; ++i) {
    const SegmentBlocks d = segment_blocks_derivative(w.ratio[i]);
    const Mat52 &u0 = w.jets[i], &u1 = w.jets[i + 1];
    w.moved_start[i] = w.map.to_quantity_gradient(d.a00 * u0 + d.a01 * u1);
    w.moved_end[i] = w.map.to_quantity_gradient(d.a01.transpose() * u0 + d.a11 * u1);
  }
  w.row_jet_gradient.resize(rows.size()), w.row_direct.resize(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    std::array<Mat52, 2>& g = w.row_jet_gradient[r];
    g[0].setZero(), g[1].setZero();
    double d_ratio = 0.0;
    for (int axis = 0; axis < 2; ++axis)
      d_ratio += w.add_jet_gradient(rows[r].segment, axis, rows[r].d_coefficients[axis], g[0], g[1]);
    w.row_direct[r] = rows[r].d_duration_s + d_ratio / w.tau;
    // In the quantities, where the solve leaves its result: g' M z = (M' g)' z.
    g[0] = w.map.to_quantity_gradient(g[0]), g[1] = w.map.to_quantity_gradient(g[1]);
  }
  std::fill(out.begin(), out.end(), 0.0);
  for (std::size_t r = 0; r < rows.size(); ++r) out[r * segments + rows[r].segment] = w.row_direct[r];
  std::vector<Mat52>& z = w.scratch;
  z.assign(n, Mat52::Zero());
  for (std::size_t j = 0; j < segments; ++j) {
    // Keyframes [down_to, last) carry duration j's response; z is zero elsewhere.
    const std::size_t down_to = band > 0 && j > band ? j - band : 0;
    const std::size_t last = band > 0 ? std::min(n, j + band + 2) : n;
    z[j] = w.moved_start[j], z[j + 1] = w.moved_end[j];
    w.solve_reduced_window(z, j, last, down_to);
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const std::size_t i = rows[r].segment;
      if (i < down_to || i + 1 >= last) continue;
      const double moved =
          w.row_jet_gradient[r][0].cwiseProduct(z[i]).sum() + w.row_jet_gradient[r][1].cwiseProduct(z[i + 1]).sum();
      out[r * segments + j] -= moved / w.tau;
    }
    std::fill(z.begin() + std::ptrdiff_t(down_to), z.begin() + std::ptrdiff_t(std::min(n, last + 1)), Mat52::Zero());
  }
}

ChainSolution solve_chain(const FlatConstants& k, std::span<const Keyframe> keyframes,
                          std::span<const double> durations_s) {
  ChainSolution result;
  ChainSolver solver;
  (void)solver.solve(k, keyframes, durations_s, result);
  return result;
}

ChainSolution solve_chain(const FlatConstants& k, std::span<const Keyframe> keyframes) {
  std::vector<double> durations;
  for (std::size_t i = 1; i < keyframes.size(); ++i) {
    const double d = keyframes[i].t_s - keyframes[i - 1].t_s;
    if (!(d > 0.0)) return {};  // times must increase strictly
    durations.push_back(d);
  }
  return solve_chain(k, keyframes, durations);
}

void crackle_gradient(const Chain& chain, std::span<double> out) {
  // A minimum-crackle segment conserves its Hamiltonian (Ostrogradsky's first integral of
  // L = (S^(5))^2): H = 2 S^(9) S^(1) - 2 S^(8) S^(2) + 2 S^(7) S^(3) - 2 S^(6) S^(4) + (S^(5))^2, and
  // the optimal cost at fixed end jets changes with the duration as dJ/dT = -H. At s = 0 of the
  // unit-time polynomial S^(k)(0) = k! c_k / T^k, so H is five products of coefficients over T^10.
  constexpr double f1 = 1, f2 = 2, f3 = 6, f4 = 24, f5 = 120, f6 = 720, f7 = 5040, f8 = 40320, f9 = 362880;
  for (std::size_t i = 0; i < chain.segments.size(); ++i) {
    const PlanarSegment& s = chain.segments[i];
    const double t2 = s.duration_s() * s.duration_s(), t4 = t2 * t2, t10 = t4 * t4 * t2;
    double h = 0.0;
    for (const Segment* axis : {&s.x, &s.y}) {
      const Coefficients& c = axis->coefficients;
      h += 2.0 * (f9 * c[9] * f1 * c[1] - f8 * c[8] * f2 * c[2] + f7 * c[7] * f3 * c[3] - f6 * c[6] * f4 * c[4]) +
           f5 * c[5] * f5 * c[5];
    }
    out[i] = -h / t10;
  }
}

std::vector<double> crackle_gradient(const Chain& chain) {
  std::vector<double> gradient(chain.segments.size());
  crackle_gradient(chain, gradient);
  return gradient;
}

}  // namespace flatnav
