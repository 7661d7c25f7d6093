#include "qp_table_builder.hpp"

#include <Eigen/Dense>

#include "flatnav/primitives/segment.hpp"

namespace flatnav::qp_tables {
namespace {

using MatL = Eigen::Matrix<long double, kSize, kSize>;
using DynL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

Matrix to_doubles(const MatL& m) {
  Matrix out{};
  Eigen::Map<Eigen::Matrix<double, kSize, kSize>>(out.data()) = m.cast<double>();
  return out;
}

/// Rows j and 5 + j: S^(j) at s = 0 and s = 1 of the monomials (integers, exact).
MatL interpolation() {
  MatL rows;
  for (int j = 0; j < 5; ++j) {
    for (int i = 0; i < kSize; ++i) {
      rows(j, i) = i == j ? falling_factorial(i, j) : 0.0;
      rows(5 + j, i) = falling_factorial(i, j);
    }
  }
  return rows;
}

/// Integral over unit time of (S^(5))^2 as c' H c.
MatL crackle_hessian() {
  MatL h = MatL::Zero();
  for (int i = 5; i < kSize; ++i)
    for (int j = 5; j < kSize; ++j) h(i, j) = falling_factorial(i, 5) * falling_factorial(j, 5) / (i + j - 9);
  return h;
}

/// w = p * w_fixed for one pattern, or false when the cost does not pin the free part down (G
/// vanishes on degree <= 4, so a free part containing such a polynomial is underdetermined).
bool pattern_map(const MatL& g, int mask, MatL& p) {
  int free_index[kSize], nf = 0;
  for (int i = 0; i < kSize; ++i)
    if (!(mask & (1 << i))) free_index[nf++] = i;
  p = MatL::Zero();
  for (int i = 0; i < kSize; ++i)
    if (mask & (1 << i)) p(i, i) = 1.0;
  if (nf == 0) return true;
  DynL gff(nf, nf), gfd = DynL::Zero(nf, kSize);
  for (int a = 0; a < nf; ++a) {
    for (int b = 0; b < nf; ++b) gff(a, b) = g(free_index[a], free_index[b]);
    for (int d = 0; d < kSize; ++d)
      if (mask & (1 << d)) gfd(a, d) = g(free_index[a], d);
  }
  const Eigen::LDLT<DynL> ldlt(gff);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
      ldlt.vectorD().minCoeff() < 1e-9L * g.diagonal().maxCoeff()) {
    return false;
  }
  const DynL free_part = -ldlt.solve(gfd);
  for (int a = 0; a < nf; ++a) p.row(free_index[a]) = free_part.row(a);
  return true;
}

}  // namespace

Tables build_tables() {
  Tables tables;
  const MatL inverse = interpolation().fullPivLu().inverse();
  const MatL g = inverse.transpose() * crackle_hessian() * inverse;
  tables.hermite_inverse = to_doubles(inverse);
  tables.hermite_cost = to_doubles(g);
  for (int mask = 0; mask < kPatterns; ++mask) {
    MatL p;
    if (!pattern_map(g, mask, p)) continue;
    tables.pattern_operators[mask] = to_doubles(inverse * p);
    tables.pattern_valid[mask] = true;
  }
  return tables;
}

}  // namespace flatnav::qp_tables
