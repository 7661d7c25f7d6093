#include "flatnav/primitives/auto_timing.hpp"

#include "timing_penalty.hpp"
#include "timing_sqp.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>

namespace flatnav {
namespace {

// Of the nonic smoothstep p(s) (rest to rest from 0 to 1): max |p'| and max |p''|.
constexpr double kSmoothstepMaxSlope = 315.0 / 128.0;
constexpr double smoothstep_max_curvature() {
  double best = 0.0;
  for (int i = 0; i <= 2000; ++i) {
    const double s = i / 2000.0;
    const double p2 = s * s * s * (2520 + s * (-12600 + s * (22680 + s * (-17640 + s * 5040))));
    best = std::max(best, p2 < 0.0 ? -p2 : p2);
  }
  return best;
}

constexpr double kBoundFactor =
    5.0;  // durations may move this far from the starting point (keeps the chain well conditioned)
// The optimizers hold their samples this far inside the limits: the exact maxima pass the samples a little.
constexpr double kSampleTarget = 0.99;
constexpr int kPenaltyRounds = 4;  // TimingMethod::kPenalty: mu grows a hundredfold per round
// mu of the penalty's first round, per second of the starting timing.
constexpr double kFirstPenaltyWeight = 10.0;
constexpr double kCruiseFraction = 0.95;      // of the speed limit, for the starting profile
constexpr double kProfileLeanFraction = 0.5;  // of g tan(lean limit): the lean ramps up, and the ball swings back first

bool has_positions(std::span<const Keyframe> keyframes) {
  for (const Keyframe& kf : keyframes) {
    for (const KeyframeAxis& a : kf.axes) {
      if (!a.x_m || !std::isfinite(*a.x_m)) return false;
    }
  }
  return true;
}

bool valid_options(const AutoTimingOptions& o, std::size_t segments) {
  if (!o.segment_speed_limits_mps.empty()) {
    if (o.segment_speed_limits_mps.size() != segments) return false;
    for (double v : o.segment_speed_limits_mps) {
      if (!(v > 0.0)) return false;  // positive, or infinity for none
    }
  }
  if (!o.initial_durations_s.empty()) {
    if (o.initial_durations_s.size() != segments) return false;
    for (double d : o.initial_durations_s) {
      if (!std::isfinite(d) || d <= 0.0) return false;
    }
  }
  return std::isfinite(o.limits.lean_limit_rad) && o.limits.lean_limit_rad > 0.0 &&
         std::isfinite(o.smoothness_weight) && o.smoothness_weight >= 0.0 && o.max_evaluations > 0 &&
         std::isfinite(o.min_duration_s) && o.min_duration_s > 0.0 && o.relative_tolerance > 0.0 &&
         o.relative_tolerance < 1.0;
}

double total(const std::vector<double>& durations) {
  double sum = 0.0;
  for (double d : durations) sum += d;
  return sum;
}

/// Each segment's exact maxima over its limits: max lean / lean limit, max speed / speed limit (0 where
/// it has no speed limit); and the maxima themselves (max_speed_mps negative where it has no speed
/// limit: then it is not worked out).
struct SegmentRatio {
  double lean = 0.0, speed = 0.0;
  double max_lean_rad = 0.0, max_speed_mps = -1.0;
  [[nodiscard]] double worst() const { return std::max(lean, speed); }
  /// How far its duration could shrink before a maximum binds, were it alone: the lean goes about as
  /// 1/T^2, the speed as 1/T. 1: at its limits (or past them).
  [[nodiscard]] double room() const { return std::min(1.0, std::max(std::sqrt(lean), speed)); }
};

std::vector<SegmentRatio> segment_ratios(const FlatConstants& k, const Chain& chain, const ChainLimits& limits,
                                         std::span<const double> segment_speed_limits) {
  std::vector<SegmentRatio> ratios(chain.segments.size());
  for (std::size_t i = 0; i < chain.segments.size(); ++i) {
    const PlanarSegment& s = chain.segments[i];
    ratios[i].max_lean_rad = max_combined_lean_rad(s, k.gravity_mps2);
    ratios[i].lean = ratios[i].max_lean_rad / limits.lean_limit_rad;
    const double speed_limit = timing::segment_speed_limit(limits, segment_speed_limits, i);
    if (!std::isfinite(speed_limit)) continue;
    ratios[i].max_speed_mps = max_speed_mps(s, k);
    ratios[i].speed = ratios[i].max_speed_mps / speed_limit;
  }
  return ratios;
}

/// The worst of max lean / lean limit and max speed / speed limit over the chain's segments.
double limit_ratio(std::span<const SegmentRatio> ratios) {
  double ratio = 0.0;
  for (const SegmentRatio& r : ratios) ratio = std::max(ratio, r.worst());
  return ratio;
}

/// The same, worked out for `chain`.
double limit_ratio(const FlatConstants& k, const Chain& chain, const ChainLimits& limits,
                   std::span<const double> segment_speed_limits) {
  return limit_ratio(segment_ratios(k, chain, limits, segment_speed_limits));
}

/// The chain's maxima from its segments' (`ratios`, of `chain`): the max speed is worked out only
/// where a segment has no speed limit.
void chain_maxima(const FlatConstants& k, const Chain& chain, std::span<const SegmentRatio> ratios,
                  AutoTimingResult& result) {
  result.max_lean_rad = 0.0, result.max_speed_mps = 0.0;
  for (std::size_t i = 0; i < ratios.size(); ++i) {
    result.max_lean_rad = std::max(result.max_lean_rad, ratios[i].max_lean_rad);
    const double speed = ratios[i].max_speed_mps >= 0.0 ? ratios[i].max_speed_mps : max_speed_mps(chain.segments[i], k);
    result.max_speed_mps = std::max(result.max_speed_mps, speed);
  }
}

/// Shortens the segments that are slower than their limits require (an optimizer stopped by its
/// tolerance leaves some): each by half the room its own maxima leave (the whole room overshoots:
/// shortening one segment raises its neighbours' maxima), re-solved and kept only while the whole
/// chain stays within the limits. Where a trial passes them, the segments that do and their
/// neighbours keep their durations and the rest are tried again with half the cut. `durations`,
/// `solution` and `ratios` are a timing within the limits, its chain and the chain's segment_ratios,
/// and stay so.
void tighten(const FlatConstants& k, std::span<const Keyframe> keyframes, const AutoTimingOptions& options,
             ChainSolver& solver, std::vector<double>& durations, ChainSolution& solution,
             std::vector<SegmentRatio>& ratios) {
  constexpr int kTrials = 6;
  constexpr double kWorthIt = 0.995;  // segments within half a per cent of their limits are left
  constexpr double kLargestCut = 0.7;
  const std::size_t n = durations.size();
  std::vector<double> trial(n);
  std::vector<char> held(n, 0);  // kept as they are in this round's retries
  ChainSolution tried;
  double step = 0.5;  // of each room: halved whenever a trial passes the limits
  for (int i = 0; i < kTrials; ++i) {
    bool any = false;
    for (std::size_t j = 0; j < n; ++j) {
      const double room = ratios[j].room();
      const double cut = room < kWorthIt && !held[j] ? 1.0 - step * (1.0 - std::max(kLargestCut, room)) : 1.0;
      trial[j] = std::max(options.min_duration_s, durations[j] * cut);
      any = any || trial[j] < durations[j];
    }
    if (!any) return;
    if (solver.solve(k, keyframes, trial, tried) != SolveStatus::kOk) return;
    std::vector<SegmentRatio> tried_ratios =
        segment_ratios(k, tried.chain, options.limits, options.segment_speed_limits_mps);
    const bool within =
        std::all_of(tried_ratios.begin(), tried_ratios.end(), [](const SegmentRatio& r) { return r.worst() <= 1.0; });
    if (within) {  // kept: a new round from this timing
      durations.swap(trial), std::swap(solution, tried), ratios.swap(tried_ratios);
      std::fill(held.begin(), held.end(), 0);
      continue;
    }
    step *= 0.5;
    for (std::size_t j = 0; j < n; ++j) {  // hold the segments past their limits, and their neighbours
      if (tried_ratios[j].worst() <= 1.0) continue;
      held[j] = 1;
      if (j > 0) held[j - 1] = 1;
      if (j + 1 < n) held[j + 1] = 1;
    }
  }
}

/// Lengthens each segment whose exact maxima pass its limits by what they pass them by (the lean goes
/// about as 1/T^2, the speed as 1/T; at most kMostStretch), once, and re-solves `solution`. The
/// optimizer then starts near the limits instead of far past them: from far past them its first
/// steps stretch the whole chain, and it spends most of its evaluations shortening it again.
void lengthen_past_limits(const FlatConstants& k, std::span<const Keyframe> keyframes, const AutoTimingOptions& options,
                          ChainSolver& solver, std::vector<double>& durations, ChainSolution& solution) {
  constexpr double kMostStretch = 2.0;
  const std::vector<SegmentRatio> ratios =
      segment_ratios(k, solution.chain, options.limits, options.segment_speed_limits_mps);
  std::vector<double> lengthened = durations;
  bool any = false;
  for (std::size_t i = 0; i < ratios.size(); ++i) {
    const double over = std::max(std::sqrt(ratios[i].lean), ratios[i].speed);
    if (over <= 1.0) continue;
    lengthened[i] *= std::min(over, kMostStretch);
    any = true;
  }
  ChainSolution tried;
  if (!any || solver.solve(k, keyframes, lengthened, tried) != SolveStatus::kOk) return;
  durations.swap(lengthened), std::swap(solution, tried);
}

std::array<double, 2> position(const Keyframe& kf) { return {*kf.axes[0].x_m, *kf.axes[1].x_m}; }

/// The speed a keyframe fixes (both axes), if it does.
std::optional<double> fixed_speed(const Keyframe& kf) {
  if (!kf.axes[0].v_mps || !kf.axes[1].v_mps) return std::nullopt;
  return std::hypot(*kf.axes[0].v_mps, *kf.axes[1].v_mps);
}

/// TimingMethod::kPenalty: rounds of a hundredfold penalty weight, from kFirstPenaltyWeight per
/// second of the starting timing, until the exact maxima meet the limits. True when they do; then
/// `solution` and `ratios` are x's chain and its segments' maxima.
bool time_by_penalty(const FlatConstants& k, std::span<const Keyframe> keyframes, const AutoTimingOptions& options,
                     const timing::Problem& problem, double start_total, ChainSolver& solver, std::vector<double>& x,
                     ChainSolution& solution, std::vector<SegmentRatio>& ratios, int& evaluations) {
  timing::PenaltyTiming penalty(problem, options.relative_tolerance, options.deadline, solver);
  std::vector<double> durations(x.size());
  bool within = false;
  for (int round = 0; round < kPenaltyRounds; ++round) {
    const int left = options.max_evaluations - penalty.evaluations();
    if (left <= 0) break;
    penalty.round(kFirstPenaltyWeight * start_total * std::pow(10.0, 2 * round), left / (kPenaltyRounds - round), x);
    for (std::size_t i = 0; i < x.size(); ++i) durations[i] = std::exp(x[i]);
    within = false;
    if (solver.solve(k, keyframes, durations, solution) != SolveStatus::kOk) break;
    ratios = segment_ratios(k, solution.chain, options.limits, options.segment_speed_limits_mps);
    within = limit_ratio(ratios) <= 1.0;
    if (within) break;
  }
  evaluations = penalty.evaluations();
  return within;
}

/// TimingMethod::kSequentialQp, from x (whose chain is `start`). True when the exact maxima meet
/// the limits; then `solution` and `ratios` are x's chain and its segments' maxima.
bool time_by_sqp(const FlatConstants& k, std::span<const Keyframe> keyframes, const AutoTimingOptions& options,
                 const timing::Problem& problem, ChainSolver& solver, ChainSolution& start, std::vector<double>& x,
                 ChainSolution& solution, std::vector<SegmentRatio>& ratios, int& evaluations) {
  const timing::SqpOptions sqp_options{options.relative_tolerance, options.max_evaluations, options.deadline};
  const timing::SqpResult optimized = timing::minimize_sqp(problem, sqp_options, solver, x, solution);
  if (!optimized.solved) solution = std::move(start);  // x is the start
  ratios = segment_ratios(k, solution.chain, options.limits, options.segment_speed_limits_mps);
  bool within = limit_ratio(ratios) <= 1.0;
  evaluations = optimized.evaluations;
  // A start far past a new segment speed cap (the closed loop's later rounds) can leave the
  // optimizer stuck past it, its trust region collapsed: from the segments lengthened where they
  // pass their limits, once more.
  if (!optimized.solved || within || options.deadline.passed()) return within;
  const std::size_t n = x.size();
  std::vector<double> durations(n);
  for (std::size_t i = 0; i < n; ++i) durations[i] = std::exp(x[i]);
  lengthen_past_limits(k, keyframes, options, solver, durations, solution);
  for (std::size_t i = 0; i < n; ++i) x[i] = std::clamp(std::log(durations[i]), problem.lower[i], problem.upper[i]);
  timing::SqpOptions again = sqp_options;
  again.max_evaluations = std::max(1, options.max_evaluations - evaluations);
  const timing::SqpResult second = timing::minimize_sqp(problem, again, solver, x, solution);
  evaluations += second.evaluations;
  if (!second.solved) return false;
  ratios = segment_ratios(k, solution.chain, options.limits, options.segment_speed_limits_mps);
  return limit_ratio(ratios) <= 1.0;
}

}  // namespace

std::vector<double> rest_to_rest_durations(const FlatConstants& k, std::span<const Keyframe> keyframes,
                                           const AutoTimingOptions& options) {
  constexpr double curvature = smoothstep_max_curvature();
  std::vector<double> durations;
  for (std::size_t i = 1; i < keyframes.size(); ++i) {
    const auto a = position(keyframes[i - 1]), b = position(keyframes[i]);
    const double distance = std::hypot(b[0] - a[0], b[1] - a[1]);
    // Rest to rest, S = (lambda1 / r) x, so the lean peaks at (lambda1/r) d max|p''| / (g T^2).
    const double for_lean =
        std::sqrt(k.lambda1 / k.radius_m * distance * curvature / (k.gravity_mps2 * options.limits.lean_limit_rad));
    const double for_speed =
        options.limits.limits_speed() ? kSmoothstepMaxSlope * distance / options.limits.speed_limit_mps : 0.0;
    durations.push_back(std::max({for_lean, for_speed, options.min_duration_s}));
  }
  return durations;
}

std::vector<double> velocity_profile_durations(const FlatConstants& k, std::span<const Keyframe> keyframes,
                                               const AutoTimingOptions& options) {
  const std::size_t n = keyframes.size();
  const double accel = kProfileLeanFraction * options.limits.accel_mps2(k.gravity_mps2);
  const double cruise = options.limits.limits_speed() ? kCruiseFraction * options.limits.speed_limit_mps : 1e9;
  std::vector<double> length(n - 1), speed(n);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const auto a = position(keyframes[i]), b = position(keyframes[i + 1]);
    length[i] = std::hypot(b[0] - a[0], b[1] - a[1]);
  }
  for (std::size_t j = 0; j < n; ++j) {
    speed[j] = cruise;
    if (const auto fixed = fixed_speed(keyframes[j])) {
      speed[j] = std::min(cruise, *fixed);
    } else if (j == 0 || j + 1 == n) {
      speed[j] = 0.0;  // an end that does not say: assume rest, the cautious guess
    } else {
      // Turning by theta within about half the shorter neighbour: radius (d/2) / tan(theta/2).
      const auto p0 = position(keyframes[j - 1]), p1 = position(keyframes[j]), p2 = position(keyframes[j + 1]);
      const double ax = p1[0] - p0[0], ay = p1[1] - p0[1], bx = p2[0] - p1[0], by = p2[1] - p1[1];
      const double theta = std::atan2(std::abs(ax * by - ay * bx), ax * bx + ay * by);
      const double half = std::tan(0.5 * theta);
      if (half > 1e-9) speed[j] = std::min(cruise, std::sqrt(accel * 0.5 * std::min(length[j - 1], length[j]) / half));
    }
  }
  for (std::size_t j = 1; j < n; ++j)
    speed[j] = std::min(speed[j], std::sqrt(speed[j - 1] * speed[j - 1] + 2 * accel * length[j - 1]));
  for (std::size_t j = n - 1; j-- > 0;)
    speed[j] = std::min(speed[j], std::sqrt(speed[j + 1] * speed[j + 1] + 2 * accel * length[j]));
  const std::vector<double> rest = rest_to_rest_durations(k, keyframes, options);
  std::vector<double> durations(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double mean = 0.5 * (speed[i] + speed[i + 1]);
    // A segment the profile barely moves through is timed as a move of its own.
    const double profile = mean > 1e-3 ? length[i] / mean : rest[i];
    durations[i] = std::clamp(profile, options.min_duration_s, rest[i] * 2.0);
  }
  return durations;
}

AutoTimingResult auto_time_chain(const FlatConstants& k, std::span<const Keyframe> keyframes,
                                 const AutoTimingOptions& options) {
  AutoTimingResult result;
  if (keyframes.size() < 2 || !has_positions(keyframes) || !valid_options(options, keyframes.size() - 1)) return result;
  if (keyframes_exceed_limits(keyframes, options.limits)) {
    result.status = SolveStatus::kLeanLimitUnreachable;
    return result;
  }
  std::vector<double> durations = options.initial_durations_s.empty()
                                      ? velocity_profile_durations(k, keyframes, options)
                                      : options.initial_durations_s;
  ChainSolver solver;
  ChainSolution start;
  if (solver.solve(k, keyframes, durations, start) != SolveStatus::kOk) {
    result.status = start.status;
    return result;
  }
  lengthen_past_limits(k, keyframes, options, solver, durations, start);
  result.initial_durations_s = durations;
  // The weight makes the starting timing stationary under uniform scaling (sum T = 9 w J) at
  // smoothness_weight 1, so the option is relative.
  const double start_total = total(durations), start_cost = start.cost;
  result.crackle_weight = start_cost > 0.0 ? options.smoothness_weight * start_total / (9.0 * start_cost) : 0.0;

  const std::size_t n = durations.size();
  std::vector<double> x(n), lower(n), upper(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = std::log(durations[i]);
    lower[i] = std::log(std::max(options.min_duration_s, durations[i] / kBoundFactor));
    upper[i] = std::log(durations[i] * kBoundFactor);
  }
  ChainLimits target = options.limits;
  target.lean_limit_rad *= kSampleTarget;
  target.speed_limit_mps *= kSampleTarget;
  std::vector<double> target_segment_limits = options.segment_speed_limits_mps;
  for (double& v : target_segment_limits) v *= kSampleTarget;
  const timing::Problem problem{&k, keyframes, target, target_segment_limits, result.crackle_weight, lower, upper};
  ChainSolution solution;
  std::vector<SegmentRatio> ratios;  // of solution
  bool within = false;               // the optimizer's timing (x) solved, within the limits: solution is its chain
  if (options.method == TimingMethod::kPenalty) {
    within =
        time_by_penalty(k, keyframes, options, problem, start_total, solver, x, solution, ratios, result.evaluations);
  } else {
    within = time_by_sqp(k, keyframes, options, problem, solver, start, x, solution, ratios, result.evaluations);
  }
  if (options.deadline.passed()) {
    result.status = SolveStatus::kDeadlinePassed;
    return result;
  }
  for (std::size_t i = 0; i < n; ++i) durations[i] = std::exp(x[i]);
  if (options.shorten_to_limits && within && !options.deadline.passed())
    tighten(k, keyframes, options, solver, durations, solution, ratios);
  // The limits are the optimizer's; should the exact maxima still pass them (the optimizers hold
  // samples of each segment), a uniform stretch of at most a few per cent settles it: first for the segments'
  // own speed limits (a speed falls about as 1/T), then, exactly, for the chain's.
  // Stretching cannot lower a speed the keyframes pin, so it stops when it stops helping, and it
  // never passes kMaxUniformStretch (once, 8 such rounds multiplied a chain's time by a million);
  // the caller sees the limits still passed and handles the interval.
  constexpr double kMaxUniformStretch = 2.0;
  double factor = 1.0, previous_over = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt < 8 && !options.segment_speed_limits_mps.empty(); ++attempt) {
    std::vector<double> scaled = durations;
    for (double& d : scaled) d *= factor;
    if (solver.solve(k, keyframes, scaled, solution) != SolveStatus::kOk) break;
    const double over = limit_ratio(k, solution.chain, options.limits, options.segment_speed_limits_mps);
    if (over <= 1.0 || over > 0.99 * previous_over || factor * over * 1.005 > kMaxUniformStretch) break;
    previous_over = over;
    factor *= over * 1.005;
  }
  result.status = SolveStatus::kOk;
  if (within && options.segment_speed_limits_mps.empty()) {  // `solution` is these durations' chain, within the limits
    chain_maxima(k, solution.chain, ratios, result);
    result.chain = std::move(solution.chain);
    result.cost = solution.cost;
  } else {
    for (double& d : durations) d *= factor;
    ChainStretch stretched = stretch_chain(k, keyframes, durations, options.limits);
    result.status = stretched.status;
    if (stretched.status != SolveStatus::kOk) return result;
    for (double& d : durations) d *= stretched.stretch_factor;
    result.stretch_factor = factor * stretched.stretch_factor;
    result.chain = std::move(stretched.chain);
    result.cost = stretched.cost;
    result.max_lean_rad = stretched.max_lean_rad;
    result.max_speed_mps = stretched.max_speed_mps;
  }
  result.durations_s = durations;
  return result;
}

}  // namespace flatnav
