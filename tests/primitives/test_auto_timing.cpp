#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "flatnav/primitives/auto_timing.hpp"
#include "../test_support.hpp"

namespace flatnav {
namespace {

using test::cmu;
constexpr double kDeg = M_PI / 180.0;

std::vector<Keyframe> path(int keyframes, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Keyframe> out;
  double x = 0, y = 0;
  for (int i = 0; i < keyframes; ++i) {
    const bool end = i == 0 || i + 1 == keyframes;
    auto axis = [&](double p) {
      return end ? KeyframeAxis{p, 0.0, 0.0, 0.0, 0.0}
                 : KeyframeAxis{p, std::nullopt, std::nullopt, std::nullopt, std::nullopt};
    };
    out.push_back({i == 0 ? 2.0 : 0.0, {axis(x), axis(y)}});
    x += 1.0 + 0.5 * u(rng);
    y += 0.8 * u(rng);
  }
  return out;
}

double total(const std::vector<double>& d) {
  double t = 0;
  for (double v : d) t += v;
  return t;
}

TEST(AutoTiming, MeetsTheLimitsAndEveryKeyframe) {
  const FlatConstants k = cmu();
  const auto keyframes = path(20, 1);
  const AutoTimingOptions options{{5 * kDeg, 1.0}};
  const AutoTimingResult r = auto_time_chain(k, keyframes, options);
  ASSERT_EQ(r.status, SolveStatus::kOk);
  ASSERT_EQ(r.durations_s.size(), 19u);
  EXPECT_LE(max_combined_lean_rad(r.solution.chain, k.gravity_mps2), 5 * kDeg * (1 + 1e-9));
  EXPECT_LE(max_speed_mps(r.solution.chain, k), 1.0 * (1 + 1e-9));
  EXPECT_EQ(r.solution.chain.start_time_s, 2.0);
  double t = 0.0;
  for (std::size_t j = 0; j + 1 < keyframes.size(); ++j) {
    const PlanarSegment& s = r.solution.chain.segments[j];
    EXPECT_NEAR(s.duration_s(), r.durations_s[j], 1e-12);
    EXPECT_NEAR(from_flat(k, s.x.jet(0.0)).x_m, *keyframes[j].axes[0].x_m, 1e-9);
    EXPECT_NEAR(from_flat(k, s.y.jet(0.0)).x_m, *keyframes[j].axes[1].x_m, 1e-9);
    t += s.duration_s();
  }
  // Flowing through the interior keyframes beats stopping at each of them.
  EXPECT_LT(t, total(rest_to_rest_durations(k, keyframes, options)));
}

TEST(AutoTiming, StageOneIsALocalMinimumOfTimePlusCrackle) {
  const FlatConstants k = cmu();
  const auto keyframes = path(8, 2);
  AutoTimingOptions options{{5 * kDeg, 1.0}};
  options.max_evaluations = 2000;
  const AutoTimingResult r = auto_time_chain(k, keyframes, options);
  ASSERT_EQ(r.status, SolveStatus::kOk);
  // Recover the weight the way the contract defines it, then probe the objective.
  const auto start = rest_to_rest_durations(k, keyframes, options);
  const double weight = total(start) / (9.0 * solve_chain(k, keyframes, start).cost);
  auto objective = [&](const std::vector<double>& d) { return total(d) + weight * solve_chain(k, keyframes, d).cost; };
  const double best = objective(r.unconstrained_durations_s);
  for (std::size_t i = 0; i < r.unconstrained_durations_s.size(); ++i) {
    for (double f : {0.98, 1.02}) {
      auto probe = r.unconstrained_durations_s;
      probe[i] *= f;
      EXPECT_GE(objective(probe), best * (1 - 1e-6)) << "segment " << i << " factor " << f;
    }
  }
}

TEST(AutoTiming, SmoothnessWeightTradesTimeForSmoothness) {
  const FlatConstants k = cmu();
  const auto keyframes = path(6, 3);
  AutoTimingOptions smooth{{0.5, 0.0}}, quick{{0.5, 0.0}};
  smooth.smoothness_weight = 4.0;
  quick.smoothness_weight = 0.25;
  const AutoTimingResult a = auto_time_chain(k, keyframes, smooth);
  const AutoTimingResult b = auto_time_chain(k, keyframes, quick);
  ASSERT_EQ(a.status, SolveStatus::kOk);
  ASSERT_EQ(b.status, SolveStatus::kOk);
  EXPECT_GT(total(a.durations_s), total(b.durations_s));
  EXPECT_LT(a.solution.cost, b.solution.cost);
}

TEST(AutoTiming, ReportsWhatCannotBeDone) {
  const FlatConstants k = cmu();
  auto keyframes = path(4, 4);
  const AutoTimingOptions options{{5 * kDeg, 1.0}};
  auto fast = keyframes;
  fast[1].axes[0].v_mps = 1.5;  // a fixed speed above the limit
  EXPECT_EQ(auto_time_chain(k, fast, options).status, SolveStatus::kLeanLimitUnreachable);
  auto missing = keyframes;
  missing[2].axes[1].x_m.reset();
  EXPECT_EQ(auto_time_chain(k, missing, options).status, SolveStatus::kInvalidInput);
  EXPECT_EQ(auto_time_chain(k, keyframes, AutoTimingOptions{{0.0, 1.0}}).status, SolveStatus::kInvalidInput);
  EXPECT_EQ(auto_time_chain(k, std::span(keyframes).first(1), options).status, SolveStatus::kInvalidInput);
}

}  // namespace
}  // namespace flatnav
