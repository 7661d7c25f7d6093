// Compiled with EIGEN_RUNTIME_NO_MALLOC and assertions on: any Eigen heap
// allocation inside the solve aborts this test.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include "../allocation_counter.hpp"
#include "flatnav/primitives/segment_qp.hpp"

namespace flatnav {
namespace {

TEST(SegmentQpNoAllocation, SolveAllocatesNothing) {
  const FlatConstants k = flat_constants(RobotModel{});
  AxisProblem p;
  p.add(at_start(Quantity::kPosition, 0.0));
  p.add(at_start(Quantity::kVelocity, 0.7));
  p.add(at_start(Quantity::kLean, 0.02));
  p.add(at_start(Quantity::kLeanRate, 0.0));
  p.add(at_start(Quantity::kLeanAccel, 0.0));
  p.add(at_end(Quantity::kVelocity, 0.0));
  p.add(at_end(Quantity::kLean, 0.0));
  p.add(at_end(Quantity::kLeanRate, 0.0));
  p.add(at_end(Quantity::kLeanAccel, 0.0));
  p.add(at_end(Quantity::kLeanAccel, 0.0));  // a redundant row exercises the row selection too
  const int before = test::allocation_count;
  Eigen::internal::set_is_malloc_allowed(false);
  const SegmentSolution sol = solve_segment(k, p, 3.0);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(test::allocation_count, before);
  EXPECT_EQ(sol.status, SolveStatus::kOk);
}

}  // namespace
}  // namespace flatnav
