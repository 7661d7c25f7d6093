#include "flatnav/primitives/chain.hpp"

#include <Eigen/Dense>
#include <array>
#include <cmath>

#include "flatnav/primitives/scale_search.hpp"

namespace flatnav {
namespace {

constexpr int kJet = 5;
constexpr int kPatterns = 1 << kJet;  // which of the 5 named quantities a keyframe fixes
constexpr double kRankThreshold = 1e-9;
constexpr double kConsistencyTolerance = 1e-8;
constexpr double kPivotTolerance = 1e-14;

using Vec5 = Eigen::Matrix<double, kJet, 1>;
using Mat5 = Eigen::Matrix<double, kJet, kJet>;
using Vec10 = Eigen::Matrix<double, 2 * kJet, 1>;
using Mat10 = Eigen::Matrix<double, 2 * kJet, 2 * kJet>;

/// i! / (i - k)! for i < 10, k < 5: the factor the k-th derivative brings to s^i.
constexpr auto kFalling = [] {
  std::array<std::array<double, kJet>, kNumCoefficients> table{};
  for (int i = 0; i < kNumCoefficients; ++i)
    for (int k = 0; k < kJet; ++k) table[i][k] = falling_factorial(i, k);
  return table;
}();

constexpr Quantity kKeyframeQuantities[kJet] = {Quantity::kPosition, Quantity::kVelocity, Quantity::kLean,
                                               Quantity::kLeanRate, Quantity::kLeanAccel};

/// The nonic as the Hermite interpolant of its end jets on unit time:
/// c = inverse * [u0; u1], and its crackle c' H c = [u0; u1]' cost [u0; u1].
struct Hermite {
  Mat10 inverse;
  Mat10 cost;
};

Hermite make_hermite() {
  Mat10 interpolation;
  for (int j = 0; j < kJet; ++j) {
    const Coefficients at_start = monomial_derivative_row(0.0, j), at_end = monomial_derivative_row(1.0, j);
    for (int i = 0; i < kNumCoefficients; ++i) interpolation(j, i) = at_start[i], interpolation(kJet + j, i) = at_end[i];
  }
  const auto table = crackle_hessian();
  Mat10 h;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) h(i, j) = table[i][j];
  Hermite hermite;
  hermite.inverse = interpolation.fullPivLu().inverse();
  hermite.cost = hermite.inverse.transpose() * h * hermite.inverse;
  return hermite;
}

const Hermite& hermite() {
  static const Hermite tables = make_hermite();  // immutable constants, computed once
  return tables;
}

/// The cost blocks of one segment in scaled jets u[k] = q[k] tau^k, times tau^9:
/// cost = [u0; u1]' [a00 a01; a01' a11] [u0; u1].
struct SegmentBlocks {
  Mat5 a00, a01, a11;
};

SegmentBlocks segment_blocks(double duration_over_tau) {
  const Mat10& g = hermite().cost;
  double power[kJet];
  power[0] = 1.0;
  for (int i = 1; i < kJet; ++i) power[i] = power[i - 1] * duration_over_tau;
  const double r4 = power[4];
  const double overall = 1.0 / (r4 * r4 * duration_over_tau);  // ratio^-9
  SegmentBlocks b;
  for (int i = 0; i < kJet; ++i) {
    for (int j = 0; j < kJet; ++j) {
      const double scale = overall * power[i] * power[j];
      b.a00(i, j) = scale * g(i, j);
      b.a01(i, j) = scale * g(i, kJet + j);
      b.a11(i, j) = scale * g(kJet + i, kJet + j);
    }
  }
  return b;
}

/// d/d(ratio) of segment_blocks(ratio): each entry carries ratio^(i + j - 9).
SegmentBlocks segment_blocks_derivative(double duration_over_tau) {
  const Mat10& g = hermite().cost;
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

/// Solves L x = b in place for lower-triangular L (fixed 5 x 5, unrolled by the compiler).
template <typename Rhs>
void lower_solve(const Mat5& l, Rhs& b) {
  for (int c = 0; c < b.cols(); ++c) {
    for (int i = 0; i < kJet; ++i) {
      double sum = b(i, c);
      for (int j = 0; j < i; ++j) sum -= l(i, j) * b(j, c);
      b(i, c) = sum / l(i, i);
    }
  }
}

/// Solves L' x = b in place.
void upper_solve(const Mat5& l, Vec5& b) {
  for (int i = kJet - 1; i >= 0; --i) {
    double sum = b(i);
    for (int j = i + 1; j < kJet; ++j) sum -= l(j, i) * b(j);
    b(i) = sum / l(i, i);
  }
}

/// How one condition pattern constrains a scaled jet: u = particular + basis z,
/// the basis padded with zero columns to 5 (the padded z entries are dummies).
struct Pattern {
  bool built = false;
  int rank = 0;
  int fixed = 0;                              // number of conditions
  std::array<int, kJet> quantity{};           // quantity index of each condition
  std::array<double, kJet> row_scale{};
  Eigen::Matrix<double, kJet, kJet> packed;   // R of the QR of the condition rows' transpose
  Eigen::Matrix<int, kJet, 1> permutation;
  Mat5 q;                                     // Q of that QR
  Mat5 basis;                                 // null space, zero-padded
};

Pattern build_pattern(const FlatConstants& k, int mask, double tau) {
  Pattern p;
  p.built = true;
  Eigen::Matrix<double, kJet, Eigen::Dynamic, Eigen::ColMajor, kJet, kJet> rows_t(kJet, 0);
  for (int qi = 0; qi < kJet; ++qi) {
    if (!(mask & (1 << qi))) continue;
    const FlatJet w = jet_weights(k, kKeyframeQuantities[qi]);
    Vec5 row;
    double power = 1.0;
    for (int j = 0; j < kJet; ++j, power /= tau) row(j) = w[j] * power;
    const double scale = row.cwiseAbs().maxCoeff();
    rows_t.conservativeResize(Eigen::NoChange, p.fixed + 1);
    rows_t.col(p.fixed) = row / scale;
    p.quantity[p.fixed] = qi;
    p.row_scale[p.fixed] = scale;
    ++p.fixed;
  }
  p.basis.setZero();
  if (p.fixed == 0) {
    p.q.setIdentity();
    p.basis.setIdentity();
    return p;
  }
  Eigen::ColPivHouseholderQR<Eigen::Matrix<double, kJet, Eigen::Dynamic, Eigen::ColMajor, kJet, kJet>> qr(rows_t);
  qr.setThreshold(kRankThreshold);
  p.rank = static_cast<int>(qr.rank());
  p.packed.setZero();
  p.packed.leftCols(p.fixed) = qr.matrixQR();
  p.permutation.setZero();
  p.permutation.head(p.fixed) = qr.colsPermutation().indices();
  p.q = qr.householderQ();
  p.basis.leftCols(kJet - p.rank) = p.q.rightCols(kJet - p.rank);
  return p;
}

/// The particular scaled jet meeting the pattern's conditions with these values; false if they contradict.
bool particular_jet(const Pattern& p, const std::array<double, kJet>& values, Vec5& out) {
  Vec5 y = Vec5::Zero();
  for (int i = 0; i < p.fixed; ++i) {
    const int row = p.permutation(i);
    const double b = values[p.quantity[row]] / p.row_scale[row];
    double sum = b;
    for (int j = 0; j < std::min(i, p.rank); ++j) sum -= p.packed(j, i) * y(j);
    if (i < p.rank) {
      y(i) = sum / p.packed(i, i);
    } else if (std::abs(sum) > kConsistencyTolerance * (1.0 + std::abs(b))) {
      return false;
    }
  }
  out = p.q * y;  // y is zero beyond the rank
  return true;
}

/// One axis of the chain: per keyframe its pattern and particular scaled jet.
struct AxisSetup {
  std::vector<int> mask;
  std::vector<Vec5> particular;
};

SolveStatus setup_axis(const FlatConstants& k, std::span<const Keyframe> keyframes, int axis, double tau,
                       std::array<Pattern, kPatterns>& patterns, AxisSetup& out) {
  out.mask.resize(keyframes.size());
  out.particular.resize(keyframes.size());
  for (std::size_t j = 0; j < keyframes.size(); ++j) {
    const KeyframeAxis& a = keyframes[j].axes[axis];
    const std::optional<double>* fields[kJet] = {&a.x_m, &a.v_mps, &a.lean_rad, &a.lean_rate_radps,
                                                 &a.lean_accel_radps2};
    int mask = 0;
    std::array<double, kJet> values{};
    for (int qi = 0; qi < kJet; ++qi) {
      if (!fields[qi]->has_value()) continue;
      if (!std::isfinite(**fields[qi])) return SolveStatus::kInvalidInput;
      mask |= 1 << qi;
      values[qi] = **fields[qi];
    }
    if (!patterns[mask].built) patterns[mask] = build_pattern(k, mask, tau);
    out.mask[j] = mask;
    if (!particular_jet(patterns[mask], values, out.particular[j])) return SolveStatus::kInconsistent;
  }
  return SolveStatus::kOk;
}

/// Block-tridiagonal Cholesky of the reduced cost K (blocks N_j' A N_k): K = L L'
/// with diagonal blocks l_[j] and sub-diagonal blocks w_[j]' (W_j = L_{j-1}^-1 K_{j-1,j}).
class ReducedFactor {
 public:
  SolveStatus factor(const std::array<Pattern, kPatterns>& patterns, const AxisSetup& axis,
                     std::span<const SegmentBlocks> blocks) {
    const std::size_t n = axis.mask.size();
    l_.resize(n);
    w_.resize(n);
    Mat5 carried = Mat5::Zero();  // W_j' W_j from the previous step
    for (std::size_t j = 0; j < n; ++j) {
      const Pattern& pattern = patterns[axis.mask[j]];
      Mat5 diagonal = Mat5::Zero();
      if (j > 0) diagonal += blocks[j - 1].a11;
      if (j + 1 < n) diagonal += blocks[j].a00;
      Mat5 reduced = pattern.fixed == 0 ? diagonal : Mat5(pattern.basis.transpose() * diagonal * pattern.basis);
      for (int d = kJet - pattern.rank; d < kJet; ++d) reduced(d, d) = 1.0;  // decoupled dummies
      const Vec5 own = reduced.diagonal();  // each direction's cost before elimination
      reduced -= carried;
      const Eigen::LLT<Mat5> llt(reduced);
      if (llt.info() != Eigen::Success) return SolveStatus::kUnderdetermined;
      l_[j] = llt.matrixL();
      // A pivot that elimination reduced to nothing (relative to its own cost) is a free direction.
      for (int d = 0; d < kJet; ++d) {
        if (!(l_[j](d, d) * l_[j](d, d) > kPivotTolerance * own(d))) return SolveStatus::kUnderdetermined;
      }
      if (j + 1 < n) {
        const Pattern& next = patterns[axis.mask[j + 1]];
        Mat5 coupling = blocks[j].a01;
        if (pattern.fixed != 0) coupling = pattern.basis.transpose() * coupling;
        if (next.fixed != 0) coupling = coupling * next.basis;
        lower_solve(l_[j], coupling);
        w_[j + 1] = coupling;
        carried.noalias() = coupling.transpose() * coupling;
      }
    }
    return SolveStatus::kOk;
  }

  /// The scaled jets u_j of the optimum.
  void solve(const std::array<Pattern, kPatterns>& patterns, const AxisSetup& axis,
             std::span<const SegmentBlocks> blocks, std::vector<Vec5>& jets) const {
    const std::size_t n = axis.mask.size();
    // The cost's gradient at u = particular, A p, per keyframe; the free part solves K z = -N' A p.
    // `jets` holds z until the end (the workspace keeps its size between calls: no allocation).
    std::vector<Vec5>& z = jets;
    z.resize(n);
    for (std::size_t j = 0; j < n; ++j) {
      Vec5 g = Vec5::Zero();
      if (j > 0) g += blocks[j - 1].a11 * axis.particular[j] + blocks[j - 1].a01.transpose() * axis.particular[j - 1];
      if (j + 1 < n) g += blocks[j].a00 * axis.particular[j] + blocks[j].a01 * axis.particular[j + 1];
      z[j] = -g;
    }
    solve_reduced(patterns, axis, z);
    for (std::size_t j = 0; j < n; ++j) jets[j] = axis.particular[j] + free_part(patterns[axis.mask[j]], z[j]);
  }

  /// In place: from a gradient g in jet space per keyframe, the reduced solution z of K z = N' g.
  void solve_reduced(const std::array<Pattern, kPatterns>& patterns, const AxisSetup& axis, std::vector<Vec5>& z) const {
    const std::size_t n = axis.mask.size();
    // Forward: L y = N' g.
    for (std::size_t j = 0; j < n; ++j) {
      const Pattern& pattern = patterns[axis.mask[j]];
      Vec5 rhs = pattern.fixed == 0 ? z[j] : Vec5(pattern.basis.transpose() * z[j]);
      rhs.tail(pattern.rank).setZero();
      if (j > 0) rhs -= w_[j].transpose() * z[j - 1];
      lower_solve(l_[j], rhs);
      z[j] = rhs;
    }
    // Backward: L' z = y.
    for (std::size_t j = n; j-- > 0;) {
      if (j + 1 < n) z[j] -= w_[j + 1] * z[j + 1];
      upper_solve(l_[j], z[j]);
    }
  }

  /// N z: a reduced vector back in jet space.
  static Vec5 free_part(const Pattern& pattern, const Vec5& z) {
    return pattern.fixed == 0 ? z : Vec5(pattern.basis * z);
  }

 private:
  std::vector<Mat5> l_;
  std::vector<Mat5> w_;
};

Segment segment_from_jets(const Vec5& u0, const Vec5& u1, double duration_s, double ratio) {
  double w[2 * kJet];
  double power = 1.0;
  for (int k = 0; k < kJet; ++k, power *= ratio) w[k] = u0(k) * power, w[kJet + k] = u1(k) * power;
  const Mat10& inverse = hermite().inverse;
  Segment s;
  // The start jet alone fixes c_0..c_4 (c_k = S^(k)(0) / k!): only the upper half needs a product.
  double factorial = 1.0;
  for (int i = 0; i < kJet; ++i) {
    s.coefficients[i] = w[i] / factorial;
    factorial *= i + 1;
  }
  for (int i = kJet; i < kNumCoefficients; ++i) {
    double c = 0.0;
    for (int j = 0; j < 2 * kJet; ++j) c += inverse(i, j) * w[j];
    s.coefficients[i] = c;
  }
  s.duration_s = duration_s;
  return s;
}

/// Every fixed quantity of every keyframe, evaluated on the chain that is returned, in its own unit:
/// a chain that misses its keyframes (durations far too short or long for double precision) is
/// never handed out.
bool meets_keyframes(const FlatConstants& k, std::span<const Keyframe> keyframes, const Chain& chain) {
  constexpr double kTolerance = 1e-6;  // relative
  for (std::size_t j = 0; j < keyframes.size(); ++j) {
    const bool last = j == chain.segments.size();
    const PlanarSegment& seg = chain.segments[last ? j - 1 : j];
    for (int axis = 0; axis < 2; ++axis) {
      const KeyframeAxis& a = keyframes[j].axes[axis];
      const std::optional<double>* fields[kJet] = {&a.x_m, &a.v_mps, &a.lean_rad, &a.lean_rate_radps, &a.lean_accel_radps2};
      const Segment& axis_segment = axis == 0 ? seg.x : seg.y;
      // A segment's start jet is its first five coefficients: S^(k)(0) = k! c_k / T^k.
      FlatJet jet{};
      if (last) {
        jet = axis_segment.jet(axis_segment.duration_s);
      } else {
        double inverse_power = 1.0;
        for (int q = 0; q < kJet; ++q, inverse_power /= axis_segment.duration_s) {
          jet[q] = kFalling[q][q] * axis_segment.coefficients[q] * inverse_power;
        }
      }
      for (int qi = 0; qi < kJet; ++qi) {
        if (!fields[qi]->has_value()) continue;
        const double want = **fields[qi], got = evaluate(k, kKeyframeQuantities[qi], jet);
        if (!(std::abs(got - want) <= kTolerance * (1.0 + std::abs(want)))) return false;
      }
    }
  }
  return true;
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

double Chain::duration_s() const {
  double total = 0.0;
  for (const PlanarSegment& s : segments) total += s.duration_s();
  return total;
}

std::vector<double> Chain::junction_times_s() const {
  std::vector<double> times{start_time_s};
  for (const PlanarSegment& s : segments) times.push_back(times.back() + s.duration_s());
  return times;
}

struct ChainSolver::Workspace {
  double tau = 1.0;
  std::vector<double> ratio;
  std::vector<SegmentBlocks> blocks;
  std::array<Pattern, kPatterns> patterns{};
  AxisSetup axes[2];
  ReducedFactor factors[2];
  bool shared_factor = false;
  std::vector<Vec5> jets[2];
  std::vector<Vec5> adjoint;  // scratch of total_duration_derivative
};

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
  const double tau = std::exp(log_sum / durations_s.size());
  w.tau = tau;
  w.ratio.resize(durations_s.size());
  w.blocks.resize(durations_s.size());
  for (std::size_t i = 0; i < w.ratio.size(); ++i) {
    w.ratio[i] = durations_s[i] / tau;
    w.blocks[i] = segment_blocks(w.ratio[i]);
  }
  for (Pattern& p : w.patterns) p.built = false;  // they depend on tau
  for (int axis = 0; axis < 2; ++axis) {
    out.status = setup_axis(k, keyframes, axis, tau, w.patterns, w.axes[axis]);
    if (out.status != SolveStatus::kOk) return out.status;
  }
  // Both axes usually fix the same quantities: then one factorization serves both.
  for (int axis = 0; axis < 2; ++axis) {
    const bool shared = axis == 1 && w.axes[1].mask == w.axes[0].mask;
    if (axis == 1) w.shared_factor = shared;
    if (!shared) {
      out.status = w.factors[axis].factor(w.patterns, w.axes[axis], w.blocks);
      if (out.status != SolveStatus::kOk) return out.status;
    }
    w.factors[shared ? 0 : axis].solve(w.patterns, w.axes[axis], w.blocks, w.jets[axis]);
  }

  out.chain.start_time_s = keyframes.front().t_s;
  out.chain.segments.resize(durations_s.size());
  for (std::size_t i = 0; i < durations_s.size(); ++i) {
    PlanarSegment& s = out.chain.segments[i];
    s.x = segment_from_jets(w.jets[0][i], w.jets[0][i + 1], durations_s[i], w.ratio[i]);
    s.y = segment_from_jets(w.jets[1][i], w.jets[1][i + 1], durations_s[i], w.ratio[i]);
    out.cost += s.x.crackle_cost() + s.y.crackle_cost();
    for (double c : s.x.coefficients) {
      if (!std::isfinite(c)) return out.status = SolveStatus::kUnderdetermined;
    }
  }
  if (!meets_keyframes(k, keyframes, out.chain)) return out.status = SolveStatus::kIllConditioned;
  return out.status = SolveStatus::kOk;
}

void ChainSolver::total_duration_derivative(const ChainFunctionGradient& partial, std::span<double> out) {
  Workspace& w = *workspace_;
  const std::size_t segments = w.ratio.size(), n = segments + 1;
  const Mat10& inverse = hermite().inverse;
  for (std::size_t i = 0; i < segments; ++i) out[i] = partial.d_duration_s[i];
  for (int axis = 0; axis < 2; ++axis) {
    // Through the coefficients c = inverse [u0 r^k; u1 r^k]: the jets' gradient, and the ratio's at fixed jets.
    std::vector<Vec5>& gradient = w.adjoint;
    gradient.assign(n, Vec5::Zero());
    for (std::size_t i = 0; i < segments; ++i) {
      const Coefficients& dc = partial.d_coefficients[i][axis];
      double power[kJet];
      power[0] = 1.0;
      for (int k = 1; k < kJet; ++k) power[k] = power[k - 1] * w.ratio[i];
      double d_ratio = 0.0;
      for (int j = 0; j < 2 * kJet; ++j) {
        double dw = 0.0;
        for (int c = 0; c < kNumCoefficients; ++c) dw += dc[c] * inverse(c, j);
        const int order = j % kJet;
        const Vec5& u = w.jets[axis][i + j / kJet];
        gradient[i + j / kJet](order) += dw * power[order];
        if (order > 0) d_ratio += dw * u(order) * order * power[order - 1];
      }
      out[i] += d_ratio / w.tau;
    }
    // The optimum moves with the durations: K dz/dT_i = -N' (dA/dT_i) u. One adjoint solve, K lambda = N' g,
    // gives every duration's share as -(N lambda)' (dA/dT_i) u.
    const ReducedFactor& factor = w.factors[axis == 1 && w.shared_factor ? 0 : axis];
    factor.solve_reduced(w.patterns, w.axes[axis], gradient);
    for (std::size_t j = 0; j < n; ++j) gradient[j] = ReducedFactor::free_part(w.patterns[w.axes[axis].mask[j]], gradient[j]);
    for (std::size_t i = 0; i < segments; ++i) {
      const SegmentBlocks d = segment_blocks_derivative(w.ratio[i]);
      const Vec5 &u0 = w.jets[axis][i], &u1 = w.jets[axis][i + 1];
      const double moved = gradient[i].dot(d.a00 * u0 + d.a01 * u1) + gradient[i + 1].dot(d.a01.transpose() * u0 + d.a11 * u1);
      out[i] -= moved / w.tau;
    }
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

double max_combined_lean_rad(const Chain& chain, double gravity_mps2) {
  double worst = 0.0;
  for (const PlanarSegment& s : chain.segments) worst = std::max(worst, max_combined_lean_rad(s, gravity_mps2));
  return worst;
}

double max_speed_mps(const Chain& chain, const FlatConstants& k) {
  double worst = 0.0;
  for (const PlanarSegment& s : chain.segments) worst = std::max(worst, max_speed_mps(s, k));
  return worst;
}

bool keyframes_exceed_limits(std::span<const Keyframe> keyframes, const ChainLimits& limits) {
  const bool limit_speed = limits.limits_speed();
  for (const Keyframe& kf : keyframes) {
    const double lean = std::hypot(kf.axes[0].lean_rad.value_or(0.0), kf.axes[1].lean_rad.value_or(0.0));
    const double speed = std::hypot(kf.axes[0].v_mps.value_or(0.0), kf.axes[1].v_mps.value_or(0.0));
    if (lean > limits.lean_limit_rad || (limit_speed && speed > limits.speed_limit_mps)) return true;
  }
  return false;
}

ChainStretch stretch_chain(const FlatConstants& k, std::span<const Keyframe> keyframes,
                           std::span<const double> durations_s, const ChainLimits& limits) {
  ChainStretch result;
  if (!std::isfinite(limits.lean_limit_rad) || limits.lean_limit_rad <= 0.0) return result;
  const bool limit_speed = limits.limits_speed();
  auto measure = [&](const ChainSolution& s) {
    double ratio = max_combined_lean_rad(s.chain, k.gravity_mps2) / limits.lean_limit_rad;
    if (limit_speed) ratio = std::max(ratio, max_speed_mps(s.chain, k) / limits.speed_limit_mps);
    return ratio;
  };
  auto finish = [&](ChainSolution s, double factor) {
    result.status = SolveStatus::kOk;
    result.max_lean_rad = max_combined_lean_rad(s.chain, k.gravity_mps2);
    result.max_speed_mps = max_speed_mps(s.chain, k);
    result.solution = std::move(s);
    result.stretch_factor = factor;
    return result;
  };

  ChainSolution first = solve_chain(k, keyframes, durations_s);
  if (first.status != SolveStatus::kOk) {
    result.status = first.status;
    return result;
  }
  const double first_ratio = measure(first);
  if (first_ratio <= 1.0) return finish(std::move(first), 1.0);
  if (keyframes_exceed_limits(keyframes, limits)) {
    result.status = SolveStatus::kLeanLimitUnreachable;
    return result;
  }

  std::vector<double> scaled(durations_s.begin(), durations_s.end());
  ChainSolution best;
  double best_scale = 0.0;
  auto trial = [&](double scale) {
    for (std::size_t i = 0; i < scaled.size(); ++i) scaled[i] = durations_s[i] * scale;
    ChainSolution s = solve_chain(k, keyframes, scaled);
    if (s.status != SolveStatus::kOk) return ScaleTrial{s.status, 0.0};
    const double ratio = measure(s);
    if (ratio <= 1.0 && (best_scale == 0.0 || scale < best_scale)) best = std::move(s), best_scale = scale;
    return ScaleTrial{SolveStatus::kOk, ratio};
  };
  const ScaleSearch search = find_shortest_scale(trial, first_ratio);
  if (search.status != SolveStatus::kOk) {
    result.status = search.status;
    return result;
  }
  return finish(std::move(best), best_scale);
}

}  // namespace flatnav
