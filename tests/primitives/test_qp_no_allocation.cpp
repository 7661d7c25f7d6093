// The segment solve must not touch the heap: the library as built, in an executable that counts
// every allocation (operator new and malloc, allocation_counter.hpp).
#include <gtest/gtest.h>

#include <cstdlib>

#include "../allocation_counter.hpp"
#include "flatnav/primitives/segment_qp.hpp"

namespace flatnav {
namespace {

TEST(SegmentQpNoAllocation, TheCounterSeesAnAllocationThroughMalloc) {
  if (!test::kCountsMalloc) GTEST_SKIP() << "a sanitizer owns malloc";
  const int before = test::allocation_count;
  void* volatile p = std::malloc(64);
  std::free(p);
  EXPECT_EQ(test::allocation_count, before + 1);
}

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
  (void)solve_segment(k, p, 3.0);            // nothing is built on first use either, but keep the check to the solve
  const int before = test::allocation_count;
  const SegmentSolution sol = solve_segment(k, p, 3.0);
  EXPECT_EQ(test::allocation_count, before);
  EXPECT_EQ(sol.status, SolveStatus::kOk);
}

}  // namespace
}  // namespace flatnav
