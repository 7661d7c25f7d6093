#include "flatnav/primitives/segment_qp.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "qp_tables.hpp"

namespace flatnav {
namespace {

constexpr int kN = kNumCoefficients;
// Relative pivot threshold below which a direction counts as not pinned down.
constexpr double kRankThreshold = 1e-9;
// Allowed violation of a (row-normalized) dependent condition before it is a contradiction.
constexpr double kConsistencyTolerance = 1e-8;
constexpr double kConditionTolerance = 1e-6;              // relative: a met condition is met to about double precision
constexpr double kWellConditioned_s[2] = {0.01, 1000.0};  // durations where the fast path needs no check

using ConditionRows = Eigen::Matrix<double, Eigen::Dynamic, kN, Eigen::RowMajor, kMaxConditions, kN>;
using ConditionValues = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxConditions, 1>;
using HighOrderBlock = Eigen::Matrix<double, 5, Eigen::Dynamic, Eigen::ColMajor, 5, kN>;
using TransposedRows = Eigen::Matrix<double, kN, Eigen::Dynamic, Eigen::ColMajor, kN, kMaxConditions>;
using Applied = Eigen::Matrix<double, kN, Eigen::Dynamic, Eigen::ColMajor, kN, kN + 1>;
using NullSpace = Eigen::Matrix<double, kN, Eigen::Dynamic, Eigen::ColMajor, kN, kN>;
using ReducedMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kN, kN>;
using ReducedVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kN, 1>;
using CoefficientVector = Eigen::Matrix<double, kN, 1>;

using HessianTable = std::array<std::array<double, kN>, kN>;

constexpr HessianTable make_falling_factorials() {
  HessianTable table{};
  for (int i = 0; i < kN; ++i) {
    for (int j = 0; j < kN; ++j) table[i][j] = j <= i ? falling_factorial(i, j) : 0.0;
  }
  return table;
}

constexpr HessianTable kFallingFactorial = make_falling_factorials();

constexpr HessianTable make_hessian() {
  HessianTable h{};
  for (int i = 5; i < kN; ++i) {
    for (int j = 5; j < kN; ++j) h[i][j] = falling_factorial(i, 5) * falling_factorial(j, 5) / (i + j - 9);
  }
  return h;
}

constexpr HessianTable kHessian = make_hessian();

bool is_finite(const FlatJet& jet) {
  for (double w : jet) {
    if (!std::isfinite(w)) return false;
  }
  return true;
}

bool valid_condition(const Condition& c) {
  return std::isfinite(c.s) && c.s >= -1e-12 && c.s <= 1.0 + 1e-12 && std::isfinite(c.value) &&
         (!c.general || is_finite(c.weights));
}

/// Unit-time row of one condition: sum_j w_j T^-j d^j/ds^j of each monomial.
void fill_row(const FlatConstants& k, const Condition& c, double duration_s, double* row) {
  const FlatJet w = c.general ? c.weights : jet_weights(k, c.quantity);
  double power[kN];  // s^0 .. s^9
  power[0] = 1.0;
  for (int i = 1; i < kN; ++i) power[i] = power[i - 1] * c.s;
  double scaled[5];  // w_j T^-j
  double time_scale = 1.0;
  for (int j = 0; j < 5; ++j, time_scale /= duration_s) scaled[j] = w[j] * time_scale;
  for (int i = 0; i < kN; ++i) {
    double value = 0.0;
    for (int j = 0; j < 5 && j <= i; ++j) {
      if (scaled[j] != 0.0) value += scaled[j] * kFallingFactorial[i][j] * power[i - j];
    }
    row[i] = value;
  }
}

/// Null-space method for the KKT system [2H A'; A 0][c; mu] = [0; b]: with
/// A' P = Q R (column-pivoted QR), c = Q1 y1 + Q2 z, where R' y = P' b fixes y1
/// and z minimizes the cost on the null space of A.
template <typename Transposed>
SolveStatus solve_null_space(const ConditionRows& a, const ConditionValues& b, CoefficientVector& c) {
  const int m = static_cast<int>(a.rows());
  Eigen::ColPivHouseholderQR<Transposed> qr(Transposed(a.transpose()));
  qr.setThreshold(kRankThreshold);
  const int rank = static_cast<int>(qr.rank());
  const auto& packed = qr.matrixQR();  // R in the upper triangle
  const auto& permutation = qr.colsPermutation().indices();
  Eigen::Matrix<double, kN, 1> y = Eigen::Matrix<double, kN, 1>::Zero();
  for (int i = 0; i < m; ++i) {
    double sum = b(permutation(i));
    for (int j = 0; j < std::min(i, rank); ++j) sum -= packed(j, i) * y(j);
    if (i < rank) {
      y(i) = sum / packed(i, i);
    } else if (std::abs(sum) > kConsistencyTolerance * (1.0 + std::abs(b(permutation(i))))) {
      return SolveStatus::kInconsistent;  // a dependent condition asks for another value
    }
  }
  // Apply Q to vectors instead of forming it: [c_p | null space] = Q [y1 0; 0 I].
  const int free = kN - rank;
  Applied applied = Applied::Zero(kN, 1 + free);
  applied.col(0).head(rank) = y.head(rank);
  applied.bottomRightCorner(free, free).setIdentity();
  applied.applyOnTheLeft(qr.householderQ());
  c = applied.col(0);
  if (free > 0) {
    const NullSpace basis = applied.rightCols(free);
    // The cost vanishes on degree <= 4, so the free directions must all move degrees 5..9.
    Eigen::ColPivHouseholderQR<HighOrderBlock> high_order(basis.bottomRows(5));
    high_order.setThreshold(kRankThreshold);
    if (free > 5 || high_order.rank() < free) {
      return SolveStatus::kUnderdetermined;
    }
    const Eigen::Map<const Eigen::Matrix<double, kN, kN, Eigen::RowMajor>> h(&kHessian[0][0]);
    const NullSpace h_basis = h * basis;
    const ReducedMatrix reduced = basis.transpose() * h_basis;
    const ReducedVector gradient = h_basis.transpose() * c;
    const Eigen::LLT<ReducedMatrix> llt(reduced);
    if (llt.info() != Eigen::Success) {
      return SolveStatus::kUnderdetermined;
    }
    c -= basis * llt.solve(gradient);
  }
  return SolveStatus::kOk;
}

/// Ten conditions that fix the nonic outright: c = A^-1 b. False when A is
/// near singular, so the caller falls back to the rank-revealing path.
bool solve_square(const ConditionRows& a, const ConditionValues& b, CoefficientVector& c) {
  const Eigen::Matrix<double, kN, kN> square = a;
  const Eigen::PartialPivLU<Eigen::Matrix<double, kN, kN>> lu(square);
  if (!(lu.rcond() > 1e-10)) return false;
  c = lu.solve(Eigen::Matrix<double, kN, 1>(b));
  return c.allFinite();
}

// ---- The fast path: precomputed solve operators per pattern of fixed end-jet components.
//
// On unit time a nonic is the Hermite interpolant of its scaled end jets w = (S^(j)(0) T^j,
// S^(j)(T) T^j), j = 0..4, and its crackle is T^-9 w' G w with G = Hinv' H Hinv independent of T.
// When the conditions fix whole jet components, the optimum over the free ones is therefore one
// linear map per pattern of fixed components, w = P w_fixed, the same for every duration: a solve
// is one 10 x 10 product, and time scaling stays exact (the T^j are applied to the values).

using Mat10 = Eigen::Matrix<double, kN, kN>;

/// The solve operator of a pattern of fixed components (qp_tables.hpp), when it is valid.
Eigen::Map<const Mat10, Eigen::Aligned16> pattern_operator(int mask) {
  return Eigen::Map<const Mat10, Eigen::Aligned16>(qp_tables::kTables.pattern_operators[mask].data());
}

/// Turns the conditions into fixed jet components when they allow it: named quantities at s = 0 or
/// 1, each end's lean fixed wherever its position is (x = a S + b S'') and its lean rate wherever its
/// velocity is. False sends the problem to the general KKT solve.
bool fixed_end_jets(const FlatConstants& k, const AxisProblem& problem, double duration_s, int& mask, double* w) {
  double value[2][6] = {};
  int seen[2] = {0, 0};
  for (const Condition& c : problem) {
    if (c.general || !(c.s == 0.0 || c.s == 1.0) ||
        static_cast<int>(c.quantity) > static_cast<int>(Quantity::kFlatOutput)) {
      return false;
    }
    const int end = c.s == 1.0 ? 1 : 0, q = static_cast<int>(c.quantity);
    if (seen[end] & (1 << q)) return false;  // repeated: the KKT path checks consistency
    seen[end] |= 1 << q;
    value[end][q] = c.value;
  }
  const double g = k.gravity_mps2, a = k.radius_m / k.lambda1, b = a * (k.lambda1 - k.lambda2) / g;
  constexpr int kX = 1 << 0, kV = 1 << 1, kLean = 1 << 2, kRate = 1 << 3, kAccel = 1 << 4, kS = 1 << 5;
  mask = 0;
  for (int end = 0; end < 2; ++end) {
    const int f = seen[end];
    double jet[5] = {};
    int fixed = 0;
    if (f & kLean) jet[2] = g * value[end][2], fixed |= 1 << 2;
    if (f & kRate) jet[3] = g * value[end][3], fixed |= 1 << 3;
    if (f & kAccel) jet[4] = g * value[end][4], fixed |= 1 << 4;
    if ((f & kX) && (f & kS)) return false;
    if (f & kX) {
      if (!(f & kLean)) return false;
      jet[0] = (value[end][0] - b * jet[2]) / a, fixed |= 1 << 0;
    }
    if (f & kS) jet[0] = value[end][5], fixed |= 1 << 0;
    if (f & kV) {
      if (!(f & kRate)) return false;
      jet[1] = (value[end][1] - b * jet[3]) / a, fixed |= 1 << 1;
    }
    double power = 1.0;
    for (int j = 0; j < 5; ++j, power *= duration_s) w[5 * end + j] = jet[j] * power;
    mask |= fixed << (5 * end);
  }
  return true;
}

}  // namespace

bool AxisProblem::add(const Condition& condition) {
  if (count_ >= kMaxConditions) return false;
  conditions_[count_++] = condition;
  return true;
}

bool AxisProblem::fixes(Quantity quantity, double s) const {
  for (const Condition& c : *this) {
    if (!c.general && c.quantity == quantity && std::abs(c.s - s) <= 1e-12) return true;
  }
  return false;
}

double AxisProblem::value_of(Quantity quantity, double s) const {
  for (const Condition& c : *this) {
    if (!c.general && c.quantity == quantity && std::abs(c.s - s) <= 1e-12) return c.value;
  }
  return 0.0;
}

std::array<std::array<double, kNumCoefficients>, kNumCoefficients> crackle_hessian() { return kHessian; }

SegmentSolution solve_segment(const FlatConstants& k, const AxisProblem& problem, double duration_s) {
  SegmentSolution result;
  if (!std::isfinite(duration_s) || duration_s <= 0.0) return result;  // kInvalidInput
  const int m = problem.size();
  for (int i = 0; i < m; ++i) {
    if (!valid_condition(problem[i])) return result;
  }
  // The precomputed operator of the pattern, where one applies and the duration keeps it well conditioned.
  int mask = 0;
  double w[kN];
  const bool moderate = duration_s >= kWellConditioned_s[0] && duration_s <= kWellConditioned_s[1];
  if (moderate && fixed_end_jets(k, problem, duration_s, mask, w) && qp_tables::kTables.pattern_valid[mask]) {
    const auto op = pattern_operator(mask);
    for (int i = 0; i < kN; ++i) {
      double c = 0.0;
      for (int j = 0; j < kN; ++j) {
        if (mask & (1 << j)) c += op(i, j) * w[j];
      }
      result.segment.coefficients[i] = c;
    }
    result.segment.duration_s = duration_s;
    result.cost = result.segment.crackle_cost();
    result.status = SolveStatus::kOk;
    return result;
  }

  // Normalized rows: each condition scaled so its largest coefficient is 1.
  ConditionRows a(m, kN);
  ConditionValues b(m);
  for (int i = 0; i < m; ++i) {
    fill_row(k, problem[i], duration_s, a.row(i).data());
    const double scale = a.row(i).cwiseAbs().maxCoeff();
    if (scale == 0.0) {
      a.row(i).setZero();
      b(i) = 0.0;
      if (problem[i].value != 0.0) {
        result.status = SolveStatus::kInconsistent;  // 0 = value != 0
        return result;
      }
      continue;
    }
    a.row(i) /= scale;
    b(i) = problem[i].value / scale;
  }

  // Up to ten conditions (the common case) are padded with zero rows to a fully
  // fixed-size 10 x 10 matrix, which Eigen unrolls; zero rows never change the rank.
  CoefficientVector c;
  SolveStatus status;
  if (m == kN && solve_square(a, b, c)) {
    status = SolveStatus::kOk;  // ten independent conditions: the QP has nothing left to choose
  } else if (m <= kN) {
    a.conservativeResize(kN, Eigen::NoChange);
    b.conservativeResize(kN);
    a.bottomRows(kN - m).setZero();
    b.tail(kN - m).setZero();
    status = solve_null_space<Eigen::Matrix<double, kN, kN>>(a, b, c);
  } else {
    status = solve_null_space<TransposedRows>(a, b, c);
  }
  if (status == SolveStatus::kOk && !c.allFinite()) status = SolveStatus::kUnderdetermined;
  if (status != SolveStatus::kOk) {
    // Conditions that determine a segment of one second but not this one: the duration is to blame.
    const bool extreme = duration_s < kWellConditioned_s[0] || duration_s > kWellConditioned_s[1];
    const bool blame_duration = (status == SolveStatus::kUnderdetermined || status == SolveStatus::kInconsistent) &&
                                extreme && solve_segment(k, problem, 1.0).status == SolveStatus::kOk;
    result.status = blame_duration ? SolveStatus::kIllConditioned : status;
    return result;
  }

  // Never return a segment that misses its own conditions: check each one in its physical unit.
  for (int i = 0; i < m; ++i) {
    double row[kN];
    fill_row(k, problem[i], duration_s, row);
    double value = 0.0;
    for (int j = 0; j < kN; ++j) value += row[j] * c(j);
    if (!(std::abs(value - problem[i].value) <= kConditionTolerance * (1.0 + std::abs(problem[i].value)))) {
      result.status = SolveStatus::kIllConditioned;
      return result;
    }
  }
  for (int i = 0; i < kN; ++i) result.segment.coefficients[i] = c(i);
  result.segment.duration_s = duration_s;
  result.cost = result.segment.crackle_cost();
  result.status = SolveStatus::kOk;
  return result;
}

PlanarSolution solve_planar(const FlatConstants& k, const PlanarProblem& problem, double duration_s) {
  PlanarSolution result;
  const SegmentSolution x = solve_segment(k, problem.x, duration_s);
  if (x.status != SolveStatus::kOk) {
    result.status = x.status;
    return result;
  }
  const SegmentSolution y = solve_segment(k, problem.y, duration_s);
  if (y.status != SolveStatus::kOk) {
    result.status = y.status;
    return result;
  }
  result.status = SolveStatus::kOk;
  result.segment = {x.segment, y.segment};
  return result;
}

}  // namespace flatnav
