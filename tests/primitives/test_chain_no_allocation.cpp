// A reused ChainSolver must not touch the heap once it has solved a chain of the same size: the
// planner and the timing optimizer re-solve chains many times a plan. Its own executable, because
// it replaces the global operator new to count every allocation through it (std::vector's, and
// Eigen's dynamic matrices, which the solver would reach only through containers of them).
#include <gtest/gtest.h>

#include <vector>

#include "../allocation_counter.hpp"
#include "flatnav/primitives/chain.hpp"
#include "flatnav/primitives/robot.hpp"

namespace flatnav {
namespace {

/// Rest at both ends, positions in between; `vary` fixes a lean on one axis in the middle, so that
/// the axes fix different quantities and each needs a factor of its own.
std::vector<Keyframe> chain_keyframes(int segments, bool vary) {
  std::vector<Keyframe> keyframes;
  for (int i = 0; i <= segments; ++i) {
    const bool end = i == 0 || i == segments;
    auto axis = [&](double p) {
      return end ? KeyframeAxis{p, 0.0, 0.0, 0.0, 0.0}
                 : KeyframeAxis{p, std::nullopt, std::nullopt, std::nullopt, std::nullopt};
    };
    keyframes.push_back({double(i), {axis(0.8 * i), axis(0.3 * (i % 3))}});
  }
  if (vary) keyframes[segments / 2].axes[0].lean_rad = 0.01;
  return keyframes;
}

TEST(ChainNoAllocation, AReusedSolverAllocatesNothing) {
  // One solver through both patterns (shared and separate axis factors) and the adjoint the timing
  // optimizer asks for; then the same again with other durations, counted.
  const FlatConstants k = Robot().flat();
  const std::vector<Keyframe> shared = chain_keyframes(50, false), separate = chain_keyframes(50, true);
  std::vector<double> durations(50);
  for (std::size_t i = 0; i < durations.size(); ++i) durations[i] = 0.8 + 0.02 * double(i);
  ChainFunctionGradient partial;
  partial.d_coefficients.assign(50, {});
  partial.d_duration_s.assign(50, 0.0);
  partial.d_coefficients[7][0][6] = 1.0;  // a function of one coefficient: the adjoint solve runs
  std::vector<double> gradient(50);
  ChainSolver solver;
  ChainSolution solution;
  auto solve_both = [&] {
    for (const std::vector<Keyframe>* keyframes : {&shared, &separate}) {
      ASSERT_EQ(solver.solve(k, *keyframes, durations, solution), SolveStatus::kOk);
      solver.total_duration_derivative(partial, gradient);
    }
  };
  solve_both();
  const int before = test::allocation_count;
  for (double& d : durations) d *= 1.1;  // other durations, the same sizes
  solve_both();
  EXPECT_EQ(test::allocation_count, before);
  EXPECT_NE(gradient[7], 0.0);  // the adjoint did run
}

}  // namespace
}  // namespace flatnav
