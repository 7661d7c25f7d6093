#include "flatnav/primitives/segment_qp.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace flatnav {
namespace {

constexpr int kN = kNumCoefficients;
constexpr int kMaxKkt = kN + kMaxConditions;
// Relative pivot threshold below which a direction counts as not pinned down.
constexpr double kRankThreshold = 1e-9;
// Allowed violation of a (row-normalized) dependent condition before it is a contradiction.
constexpr double kConsistencyTolerance = 1e-8;

using ConditionRows = Eigen::Matrix<double, Eigen::Dynamic, kN, Eigen::RowMajor, kMaxConditions, kN>;
using ConditionValues = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxConditions, 1>;
using LowOrderBlock = Eigen::Matrix<double, Eigen::Dynamic, 5, Eigen::ColMajor, kMaxConditions, 5>;
using TransposedRows = Eigen::Matrix<double, kN, Eigen::Dynamic, Eigen::ColMajor, kN, kMaxConditions>;
using KktMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxKkt, kMaxKkt>;
using KktVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxKkt, 1>;
using CoefficientVector = Eigen::Matrix<double, kN, 1>;

constexpr double falling_factorial(int k, int j) {
  double value = 1.0;
  for (int i = 0; i < j; ++i) value *= static_cast<double>(k - i);
  return value;
}

using HessianTable = std::array<std::array<double, kN>, kN>;

constexpr HessianTable make_hessian() {
  HessianTable h{};
  for (int i = 5; i < kN; ++i) {
    for (int j = 5; j < kN; ++j) h[i][j] = falling_factorial(i, 5) * falling_factorial(j, 5) / (i + j - 9);
  }
  return h;
}

constexpr HessianTable kHessian = make_hessian();
// Scaling H to unit size keeps the KKT matrix balanced against the normalized condition rows.
constexpr double kHessianScale = 1.0 / kHessian[kN - 1][kN - 1];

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
  for (int i = 0; i < kN; ++i) row[i] = 0.0;
  double time_scale = 1.0;
  for (int j = 0; j < 5; ++j) {
    if (w[j] != 0.0) {
      const Coefficients mono = monomial_derivative_row(c.s, j);
      for (int i = 0; i < kN; ++i) row[i] += w[j] * time_scale * mono[i];
    }
    time_scale /= duration_s;
  }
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

  // Normalized rows: each condition scaled so its largest coefficient is 1.
  ConditionRows a(m, kN);
  ConditionValues b(m);
  for (int i = 0; i < m; ++i) {
    if (!valid_condition(problem[i])) return result;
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

  // The cost vanishes on degree <= 4: the conditions alone must fix that part.
  Eigen::ColPivHouseholderQR<LowOrderBlock> low_order(a.leftCols<5>());
  low_order.setThreshold(kRankThreshold);
  if (m < 5 || low_order.rank() < 5) {
    result.status = SolveStatus::kUnderdetermined;
    return result;
  }

  // Keep a linearly independent subset of the conditions for the KKT system.
  Eigen::ColPivHouseholderQR<TransposedRows> row_selection(a.transpose());
  row_selection.setThreshold(kRankThreshold);
  const int rank = static_cast<int>(row_selection.rank());
  const auto& permutation = row_selection.colsPermutation().indices();

  const int n = kN + rank;
  KktMatrix kkt = KktMatrix::Zero(n, n);
  KktVector rhs = KktVector::Zero(n);
  for (int i = 0; i < kN; ++i) {
    for (int j = 0; j < kN; ++j) kkt(i, j) = 2.0 * kHessianScale * kHessian[i][j];
  }
  for (int r = 0; r < rank; ++r) {
    const int row = permutation(r);
    kkt.block<1, kN>(kN + r, 0) = a.row(row);
    kkt.block<kN, 1>(0, kN + r) = a.row(row).transpose();
    rhs(kN + r) = b(row);
  }
  Eigen::PartialPivLU<KktMatrix> lu(kkt);
  const KktVector solution = lu.solve(rhs);
  const CoefficientVector c = solution.head<kN>();
  if (!c.allFinite()) {
    result.status = SolveStatus::kUnderdetermined;
    return result;
  }

  // Every condition, also the dropped dependent ones, must hold.
  const ConditionValues residual = a * c - b;
  for (int i = 0; i < m; ++i) {
    if (std::abs(residual(i)) > kConsistencyTolerance * (1.0 + std::abs(b(i)))) {
      result.status = SolveStatus::kInconsistent;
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
