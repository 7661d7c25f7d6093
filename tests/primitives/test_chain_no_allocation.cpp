// A reused ChainSolver must not touch the heap once it has solved a chain of the same size: the
// planner and the timing optimizer re-solve chains many times a plan. Its own executable, because
// it replaces the global operator new to count every allocation (Eigen's, std::vector's, any).
#include <gtest/gtest.h>

#include <vector>

#include "flatnav/primitives/chain.hpp"
#include "flatnav/primitives/robot.hpp"
#include "../allocation_counter.hpp"

namespace flatnav {
namespace {

/// Rest at both ends, positions in between; `vary` fixes a lean on one axis in the middle, so that
/// the axes fix different quantities and each needs a factor of its own.
std::vector<Keyframe> chain_keyframes(int segments, bool vary) {
  std::vector<Keyframe> keyframes;
  for (int i = 0; i <= segments; ++i) {
    const bool end = i == 0 || i == segments;
    auto axis = [&](double p) {
      return end ? KeyframeAxis{p, 0.0, 0.0, 0.0, 0.0} : KeyframeAxis{p, std::nullopt, std::nullopt, std::nullopt, std::nullopt};
    };
    keyframes.push_back({double(i), {axis(0.8 * i), axis(0.3 * (i % 3))}});
  }
  if (vary) keyframes[segments / 2].axes[0].lean_rad = 0.01;
  return keyframes;
}

TEST(ChainNoAllocation, AReusedSolverAllocatesNothing) {
  const FlatConstants k = Robot().flat();
  for (bool vary : {false, true}) {
    const std::vector<Keyframe> keyframes = chain_keyframes(50, vary);
    std::vector<double> durations(50);
    for (std::size_t i = 0; i < durations.size(); ++i) durations[i] = 0.8 + 0.02 * double(i);
    ChainSolver solver;
    ChainSolution solution;
    ASSERT_EQ(solver.solve(k, keyframes, durations, solution), SolveStatus::kOk);
    const int before = test::allocation_count;
    // Other durations, the same sizes: the workspace and the returned chain are reused.
    for (double& d : durations) d *= 1.1;
    ASSERT_EQ(solver.solve(k, keyframes, durations, solution), SolveStatus::kOk);
    EXPECT_EQ(test::allocation_count, before) << (vary ? "axes fixing different quantities" : "axes fixing the same");
  }
}

}  // namespace
}  // namespace flatnav
