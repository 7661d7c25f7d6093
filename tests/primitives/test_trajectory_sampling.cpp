// Sampling a chain at a fixed step: the count and the ranges that split it between threads.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "../test_support.hpp"
#include "flatnav/primitives/keyframe.hpp"
#include "flatnav/primitives/segment_qp.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav {
namespace {

const FlatConstants kCmu = test::cmu();

/// A chain of rest-to-rest segments of these durations, each moving as far as its duration allows
/// gently (a fraction of a millisecond moves nothing).
Chain chain_of(const std::vector<double>& durations_s, double start_time_s) {
  Chain chain{{}, start_time_s};
  double x = 0.0;
  for (double d : durations_s) {
    const double step_m = d < 0.1 ? 0.0 : 0.1 * d * d;
    const PlanarSolution s = solve_planar(
        kCmu, planar_problem(test::rest_keyframe(0.0, x, 0.0), test::rest_keyframe(d, x + step_m, 0.5 * step_m)), d);
    EXPECT_EQ(s.status, SolveStatus::kOk) << d;
    chain.segments.push_back(s.segment);
    x += step_m;
  }
  return chain;
}

bool same_sample(const TrajectorySample& a, const TrajectorySample& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;  // bit for bit: the same evaluation, not a close one
}

TEST(TrajectorySampling, CountIsTheNumberOfSamplesForStepsThatDivideTheDurationOrNearlyDo) {
  // Durations that are whole steps, a hair over or under (the last step shorter than a thousandth of
  // one merges into the end), and fractions.
  for (const double dt : {0.002, 0.01, 0.1, 0.3}) {
    for (const double total : {0.001, 1.0, 2.0 + dt * 5e-4, 2.0 + dt * 2e-3, 2.0 - dt * 5e-4, 3.3, 7.0 / 3.0}) {
      const Chain chain = chain_of({total * 0.25, total * 0.75}, 1e9);
      // One sample at every i dt before the end's last thousandth of a step, then the end's.
      const long count = sample_count(chain, dt);
      const double before_end_s = chain.duration_s() - dt * 1e-3;
      ASSERT_GE(count, 1);
      EXPECT_GE(static_cast<double>(count - 1) * dt, before_end_s) << "dt " << dt << " total " << total;
      if (count >= 2) {
        EXPECT_LT(static_cast<double>(count - 2) * dt, before_end_s) << "dt " << dt << " total " << total;
      }
      EXPECT_EQ(static_cast<long>(sample_trajectory(kCmu, chain, dt).size()), count);
    }
  }
  EXPECT_EQ(sample_count(Chain{}, 0.01), 0);
}

TEST(TrajectorySampling, RangesTogetherAreTheWholeSamplingBitForBit) {
  const Chain chain = chain_of({0.7, 1.3, 0.45, 2.0}, 12.5);
  const double dt = 0.002;
  const auto whole = sample_trajectory(kCmu, chain, dt);
  const long count = sample_count(chain, dt);
  ASSERT_EQ(count, static_cast<long>(whole.size()));
  // Cuts inside segments, at the end sample, and past the count.
  for (const long cut : {1L, 333L, 350L, count - 1, count}) {
    std::vector<TrajectorySample> parts;
    const auto keep = [&](const TrajectorySample& s) { parts.push_back(s); };
    visit_samples(kCmu, chain, dt, 0, cut, keep);
    EXPECT_EQ(static_cast<long>(parts.size()), cut);
    visit_samples(kCmu, chain, dt, cut, count + 10, keep);
    ASSERT_EQ(parts.size(), whole.size()) << "cut " << cut;
    for (std::size_t i = 0; i < whole.size(); ++i) ASSERT_TRUE(same_sample(parts[i], whole[i])) << "cut " << cut;
  }
  std::vector<TrajectorySample> none;
  visit_samples(kCmu, chain, dt, count, count + 5, [&](const TrajectorySample& s) { none.push_back(s); });
  EXPECT_TRUE(none.empty());
  EXPECT_DOUBLE_EQ(whole.back().t_s, chain.end_time_s());
}

}  // namespace
}  // namespace flatnav
