// The QP's tables are compiled in as constant data (no solve builds one): they must be exactly what
// the long-double builder computes, and they must be the QP's own (a pattern's operator reproduces
// its fixed end jets and leaves the crackle stationary in the free ones).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstring>

#include "flatnav/primitives/segment.hpp"
#include "qp_tables.hpp"

namespace flatnav::qp_tables {
namespace {

using Mat10 = Eigen::Matrix<double, kSize, kSize>;

/// Rows j and 5 + j: S^(j) at s = 0 and at s = 1 of the monomials, from segment.hpp's own rows.
Mat10 end_jet_rows() {
  Mat10 rows;
  for (int j = 0; j < 5; ++j) {
    const Coefficients at0 = monomial_derivative_row(0.0, j), at1 = monomial_derivative_row(1.0, j);
    for (int i = 0; i < kSize; ++i) rows(j, i) = at0[i], rows(5 + j, i) = at1[i];
  }
  return rows;
}

TEST(QpTables, CompiledTablesAreTheBuildersToTheBit) {
  const Tables built = build_tables();
  EXPECT_EQ(std::memcmp(built.hermite_inverse.data(), kTables.hermite_inverse.data(), sizeof(Matrix)), 0);
  EXPECT_EQ(std::memcmp(built.hermite_cost.data(), kTables.hermite_cost.data(), sizeof(Matrix)), 0);
  int valid = 0;
  for (int mask = 0; mask < kPatterns; ++mask) {
    ASSERT_EQ(built.pattern_valid[mask], kTables.pattern_valid[mask]) << "mask " << mask;
    ASSERT_EQ(std::memcmp(built.pattern_operators[mask].data(), kTables.pattern_operators[mask].data(), sizeof(Matrix)),
              0)
        << "mask " << mask;
    valid += kTables.pattern_valid[mask];
  }
  // Nothing fixed leaves the quartic part free (the crackle does not see it); everything fixed is valid.
  EXPECT_FALSE(kTables.pattern_valid[0]);
  EXPECT_TRUE(kTables.pattern_valid[kPatterns - 1]);
  EXPECT_GT(valid, 100);
}

TEST(QpTables, HermiteInverseInterpolatesTheEndJets) {
  const Eigen::Map<const Mat10> inverse(kTables.hermite_inverse.data());
  const Mat10 rows = end_jet_rows();
  EXPECT_LT((rows * inverse - Mat10::Identity()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(QpTables, APatternsOperatorKeepsItsFixedComponentsAndIsOptimalInTheFreeOnes) {
  const Eigen::Map<const Mat10> cost(kTables.hermite_cost.data());
  const Mat10 rows = end_jet_rows();
  Eigen::Matrix<double, kSize, 1> w;
  for (int i = 0; i < kSize; ++i) w(i) = 0.3 * i - 1.1;
  for (int mask : {0b0000011111, 0b0001111111, 0b1111100111, 0b0011100111}) {
    ASSERT_TRUE(kTables.pattern_valid[mask]) << mask;
    const Eigen::Map<const Mat10> op(kTables.pattern_operators[mask].data());
    Eigen::Matrix<double, kSize, 1> fixed = Eigen::Matrix<double, kSize, 1>::Zero();
    for (int i = 0; i < kSize; ++i)
      if (mask & (1 << i)) fixed(i) = w(i);
    const Eigen::Matrix<double, kSize, 1> jets = rows * (op * fixed);
    const Eigen::Matrix<double, kSize, 1> gradient = 2.0 * cost * jets;
    for (int i = 0; i < kSize; ++i) {
      if (mask & (1 << i))
        EXPECT_NEAR(jets(i), w(i), 1e-9) << "mask " << mask << " component " << i;
      else
        EXPECT_NEAR(gradient(i), 0.0, 1e-6) << "mask " << mask << " free component " << i;
    }
  }
}

}  // namespace
}  // namespace flatnav::qp_tables
