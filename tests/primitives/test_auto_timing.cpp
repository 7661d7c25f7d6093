#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../test_support.hpp"
#include "flatnav/primitives/auto_timing.hpp"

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
  const AutoTimingOptions options = auto_timing_within({5 * kDeg, 1.0});
  const AutoTimingResult r = auto_time_chain(k, keyframes, options);
  ASSERT_EQ(r.status, SolveStatus::kOk);
  ASSERT_EQ(r.durations_s.size(), 19u);
  EXPECT_LE(max_combined_lean_rad(r.chain, k.gravity_mps2), 5 * kDeg * (1 + 1e-9));
  EXPECT_LE(max_speed_mps(r.chain, k), 1.0 * (1 + 1e-9));
  // The maxima reported are the chain's own.
  EXPECT_DOUBLE_EQ(r.max_lean_rad, max_combined_lean_rad(r.chain, k.gravity_mps2));
  EXPECT_DOUBLE_EQ(r.max_speed_mps, max_speed_mps(r.chain, k));
  EXPECT_EQ(r.chain.start_time_s, 2.0);
  double t = 0.0;
  for (std::size_t j = 0; j + 1 < keyframes.size(); ++j) {
    const PlanarSegment& s = r.chain.segments[j];
    EXPECT_NEAR(s.duration_s(), r.durations_s[j], 1e-12);
    EXPECT_NEAR(from_flat(k, s.x.jet(0.0)).x_m, *keyframes[j].axes[0].x_m, 1e-9);
    EXPECT_NEAR(from_flat(k, s.y.jet(0.0)).x_m, *keyframes[j].axes[1].x_m, 1e-9);
    t += s.duration_s();
  }
  // Flowing through the interior keyframes beats stopping at each of them.
  EXPECT_LT(t, total(rest_to_rest_durations(k, keyframes, options)));
}

double limit_ratio(const FlatConstants& k, const Chain& chain, const ChainLimits& limits) {
  return std::max(max_combined_lean_rad(chain, k.gravity_mps2) / limits.lean_limit_rad,
                  max_speed_mps(chain, k) / limits.speed_limit_mps);
}

/// The worst exact limit ratio of segments [from, to) of the chain.
double local_limit_ratio(const FlatConstants& k, const Chain& chain, const ChainLimits& limits, std::size_t from,
                         std::size_t to) {
  double worst = 0.0;
  for (std::size_t i = from; i < std::min(to, chain.segments.size()); ++i) {
    worst = std::max({worst, max_combined_lean_rad(chain.segments[i], k.gravity_mps2) / limits.lean_limit_rad,
                      max_speed_mps(chain.segments[i], k) / limits.speed_limit_mps});
  }
  return worst;
}

TEST(AutoTiming, NoSegmentCanBeShortenedAloneWithoutItsNeighbourhoodReachingTheLimits) {
  // Optimality of time alone (no crackle weight), locally: shortening any one segment by 5% takes it
  // or a segment up to three away to within a per cent of a limit (the optimizer holds its samples
  // 1% inside them). A timing stopped short leaves segments with room, which fail this.
  const FlatConstants k = cmu();
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const auto keyframes = path(12, seed);
    AutoTimingOptions options = auto_timing_within({5 * kDeg, 1.0});
    options.smoothness_weight = 0.0;
    const AutoTimingResult r = auto_time_chain(k, keyframes, options);
    ASSERT_EQ(r.status, SolveStatus::kOk) << seed;
    for (std::size_t i = 0; i < r.durations_s.size(); ++i) {
      std::vector<double> shorter = r.durations_s;
      shorter[i] *= 0.95;
      const ChainSolution tried = solve_chain(k, keyframes, shorter);
      ASSERT_EQ(tried.status, SolveStatus::kOk) << seed << " segment " << i;
      EXPECT_GT(local_limit_ratio(k, tried.chain, options.limits, i > 2 ? i - 3 : 0, i + 4), 0.99)
          << seed << " segment " << i;
    }
  }
}

TEST(AutoTiming, BothMethodsMeetTheLimitsAndTheSequentialQpMatchesThePolishedPenaltyInFewerSolves) {
  const FlatConstants k = cmu();
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const auto keyframes = path(16, seed);
    AutoTimingOptions sqp = auto_timing_within({5 * kDeg, 1.0}), penalty = sqp;
    penalty.method = TimingMethod::kPenalty;
    const AutoTimingResult a = auto_time_chain(k, keyframes, sqp), b = auto_time_chain(k, keyframes, penalty);
    ASSERT_EQ(a.status, SolveStatus::kOk) << seed;
    ASSERT_EQ(b.status, SolveStatus::kOk) << seed;
    EXPECT_LE(limit_ratio(k, a.chain, sqp.limits), 1.0 + 1e-9) << seed;
    EXPECT_LE(limit_ratio(k, b.chain, penalty.limits), 1.0 + 1e-9) << seed;
    // At this tolerance the penalty polishes for long; the SQP stops within a few parts in a thousand of it.
    EXPECT_LE(total(a.durations_s), 1.005 * total(b.durations_s)) << seed;
    EXPECT_LT(a.evaluations, b.evaluations) << seed;
  }
}

TEST(AutoTiming, ShorteningToTheLimitsIsFasterAndKeepsThem) {
  const FlatConstants k = cmu();
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const auto keyframes = path(16, seed);
    AutoTimingOptions plain = auto_timing_within({5 * kDeg, 1.0}), shortened = plain;
    shortened.shorten_to_limits = true;
    const AutoTimingResult a = auto_time_chain(k, keyframes, plain), b = auto_time_chain(k, keyframes, shortened);
    ASSERT_EQ(b.status, SolveStatus::kOk) << seed;
    EXPECT_LE(limit_ratio(k, b.chain, shortened.limits), 1.0 + 1e-9) << seed;
    EXPECT_LE(total(b.durations_s), total(a.durations_s) + 1e-9) << seed;
    EXPECT_GE(limit_ratio(k, b.chain, shortened.limits), 0.99) << seed;  // a limit binds
    // The reported maxima are the shortened chain's, not those of the optimizer's timing.
    EXPECT_DOUBLE_EQ(b.max_lean_rad, max_combined_lean_rad(b.chain, k.gravity_mps2)) << seed;
    EXPECT_DOUBLE_EQ(b.max_speed_mps, max_speed_mps(b.chain, k)) << seed;
  }
}

TEST(AutoTiming, SegmentsALooseOptimizerLeavesSlowAreShortenedToTheirLimits) {
  const FlatConstants k = cmu();
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const auto keyframes = path(16, seed);
    AutoTimingOptions tight = auto_timing_within({5 * kDeg, 1.0});
    tight.shorten_to_limits = true;
    AutoTimingOptions loose = tight;
    tight.relative_tolerance = 1e-6;
    loose.relative_tolerance = 3e-3;  // the optimizer stops early
    const AutoTimingResult a = auto_time_chain(k, keyframes, tight), b = auto_time_chain(k, keyframes, loose);
    ASSERT_EQ(a.status, SolveStatus::kOk) << seed;
    ASSERT_EQ(b.status, SolveStatus::kOk) << seed;
    EXPECT_LE(limit_ratio(k, b.chain, loose.limits), 1.0 + 1e-9) << seed;
    EXPECT_LE(total(b.durations_s), 1.07 * total(a.durations_s)) << seed;  // near the polished timing
    EXPECT_LE(b.evaluations, a.evaluations) << seed;
  }
  AutoTimingOptions bad = auto_timing_within({5 * kDeg, 1.0});
  bad.relative_tolerance = 0.0;
  EXPECT_EQ(auto_time_chain(k, path(4, 1), bad).status, SolveStatus::kInvalidInput);
}

TEST(AutoTiming, TheOptimizerStartsFromTheProfileLengthenedWhereItPassesTheLimits) {
  const FlatConstants k = cmu();
  const AutoTimingOptions options = auto_timing_within({5 * kDeg, 1.0});
  int lengthened = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const auto keyframes = path(16, seed);
    const std::vector<double> profile = velocity_profile_durations(k, keyframes, options);
    const AutoTimingResult r = auto_time_chain(k, keyframes, options);
    ASSERT_EQ(r.status, SolveStatus::kOk) << seed;
    ASSERT_EQ(r.initial_durations_s.size(), profile.size()) << seed;
    const Chain from_profile = solve_chain(k, keyframes, profile).chain;
    for (std::size_t i = 0; i < profile.size(); ++i) {
      const PlanarSegment& s = from_profile.segments[i];
      const double over = std::max(std::sqrt(max_combined_lean_rad(s, k.gravity_mps2) / options.limits.lean_limit_rad),
                                   max_speed_mps(s, k) / options.limits.speed_limit_mps);
      // Lengthened by what its maxima passed the limits by (at most twice), and only then.
      EXPECT_NEAR(r.initial_durations_s[i], profile[i] * std::clamp(over, 1.0, 2.0), 1e-9 * profile[i])
          << seed << " segment " << i;
      lengthened += over > 1.0;
    }
    EXPECT_LE(limit_ratio(k, solve_chain(k, keyframes, r.initial_durations_s).chain, options.limits),
              limit_ratio(k, from_profile, options.limits))
        << seed;
  }
  EXPECT_GT(lengthened, 0);  // the profile passes the limits somewhere: the test tests something
}

TEST(AutoTiming, TheTimingIsALocalMinimumOfTimePlusCrackleWithinTheLimits) {
  const FlatConstants k = cmu();
  const auto keyframes = path(8, 2);
  AutoTimingOptions options = auto_timing_within({5 * kDeg, 1.0});
  options.max_evaluations = 2000;
  const AutoTimingResult r = auto_time_chain(k, keyframes, options);
  ASSERT_EQ(r.status, SolveStatus::kOk);
  auto objective = [&](const std::vector<double>& d) {
    return total(d) + r.crackle_weight * solve_chain(k, keyframes, d).cost;
  };
  const double best = objective(r.durations_s);
  int active = 0;
  for (std::size_t i = 0; i < r.durations_s.size(); ++i) {
    for (double f : {0.95, 1.05}) {
      auto probe = r.durations_s;
      probe[i] *= f;
      // Either the probe is worse, or it is faster only by breaking a limit.
      const bool breaks_a_limit = limit_ratio(k, solve_chain(k, keyframes, probe).chain, options.limits) > 1.0;
      active += breaks_a_limit;
      if (!breaks_a_limit) {
        EXPECT_GE(objective(probe), best * (1 - 1e-4)) << "segment " << i << " factor " << f;
      }
    }
  }
  EXPECT_GT(active, 0);  // the limits, not the crackle alone, set the pace
}

TEST(AutoTiming, TheLimitsAreTheOptimizersNotAStretchAfterwards) {
  const FlatConstants k = cmu();
  const ChainLimits limits{5 * kDeg, 1.0};
  const double accel = k.gravity_mps2 * std::tan(limits.lean_limit_rad);
  for (unsigned seed = 1; seed <= 5; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Keyframe> keyframes;
    double x = 0, y = 0;
    for (int i = 0; i < 10; ++i) {  // ten keyframes about 2 m apart, nearly straight
      const bool end = i == 0 || i == 9;
      auto axis = [&](double p) {
        return end ? KeyframeAxis{p, 0.0, 0.0, 0.0, 0.0}
                   : KeyframeAxis{p, std::nullopt, std::nullopt, std::nullopt, std::nullopt};
      };
      keyframes.push_back({0.0, {axis(x), axis(y)}});
      x += 2.0 + 0.5 * u(rng);
      y += 0.5 * u(rng);
    }
    const Keyframe& last = keyframes.back();
    const double distance = std::hypot(*last.axes[0].x_m, *last.axes[1].x_m);
    const double lower_bound = distance / limits.speed_limit_mps + limits.speed_limit_mps / accel;
    const AutoTimingResult r = auto_time_chain(k, keyframes, auto_timing_within(limits));
    ASSERT_EQ(r.status, SolveStatus::kOk) << seed;
    EXPECT_EQ(r.stretch_factor, 1.0) << seed;
    EXPECT_LE(limit_ratio(k, r.chain, limits), 1.0 + 1e-9) << seed;
    EXPECT_LT(r.chain.duration_s() / lower_bound, 1.3) << seed;
    // The velocity profile it started from was already near; the optimizer kept it feasible.
    EXPECT_LT(r.chain.duration_s(), 1.1 * total(r.initial_durations_s)) << seed;
  }
}

TEST(AutoTiming, SmoothnessWeightTradesTimeForSmoothness) {
  const FlatConstants k = cmu();
  const auto keyframes = path(6, 3);
  AutoTimingOptions smooth = auto_timing_within({0.5, 0.0}), quick = auto_timing_within({0.5, 0.0});
  smooth.smoothness_weight = 4.0;
  quick.smoothness_weight = 0.25;
  const AutoTimingResult a = auto_time_chain(k, keyframes, smooth);
  const AutoTimingResult b = auto_time_chain(k, keyframes, quick);
  ASSERT_EQ(a.status, SolveStatus::kOk);
  ASSERT_EQ(b.status, SolveStatus::kOk);
  EXPECT_GT(total(a.durations_s), total(b.durations_s));
  EXPECT_LT(a.cost, b.cost);
}

TEST(AutoTiming, ReportsWhatCannotBeDone) {
  const FlatConstants k = cmu();
  auto keyframes = path(4, 4);
  const AutoTimingOptions options = auto_timing_within({5 * kDeg, 1.0});
  auto fast = keyframes;
  fast[1].axes[0].v_mps = 1.5;  // a fixed speed above the limit
  EXPECT_EQ(auto_time_chain(k, fast, options).status, SolveStatus::kLeanLimitUnreachable);
  auto missing = keyframes;
  missing[2].axes[1].x_m.reset();
  EXPECT_EQ(auto_time_chain(k, missing, options).status, SolveStatus::kInvalidInput);
  EXPECT_EQ(auto_time_chain(k, keyframes, auto_timing_within({0.0, 1.0})).status, SolveStatus::kInvalidInput);
  EXPECT_EQ(auto_time_chain(k, std::span(keyframes).first(1), options).status, SolveStatus::kInvalidInput);
}

}  // namespace
}  // namespace flatnav
