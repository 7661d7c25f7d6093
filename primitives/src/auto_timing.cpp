#include "flatnav/primitives/auto_timing.hpp"

#include <nlopt.h>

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
constexpr int kPenaltyRounds = 4;  // mu grows a hundredfold per round until the exact maxima meet the limits
// mu of the first round, per second of the starting timing. Softer first rounds converge further but
// leave more segments past the penalty's target, each needing the adjoint: a trade of a little
// duration for planning time (bench_planner).
constexpr double kFirstPenaltyWeight = 10.0;
constexpr double kPenaltyTarget = 0.99;       // the penalty aims this far inside the limits: the samples miss a little
constexpr int kSamples = 11;                  // per segment, s = 0, 0.1, ..., 1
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

/// The monomial rows of the first three derivatives at the penalty's sample points, one block of
/// kSamples rows per derivative order: one fixed-size product gives a segment's samples.
using SampleMatrix = Eigen::Matrix<double, 3 * kSamples, kNumCoefficients, Eigen::RowMajor>;
using SampleValues = Eigen::Matrix<double, 3 * kSamples, 2>;  // per sample row, both axes
constexpr auto kSampleRowTable = [] {
  std::array<double, 3 * kSamples * kNumCoefficients> table{};  // row-major, as SampleMatrix
  for (int order = 1; order <= 3; ++order) {
    for (int m = 0; m < kSamples; ++m) {
      const double s = double(m) / (kSamples - 1);
      double power = 1.0;
      for (int j = order; j < kNumCoefficients; ++j, power *= s) {
        table[((order - 1) * kSamples + m) * kNumCoefficients + j] = falling_factorial(j, order) * power;
      }
    }
  }
  return table;
}();
struct SampleRows {
  Eigen::Map<const SampleMatrix> rows{kSampleRowTable.data()};  // a compile-time table
};

/// The speed limit of segment i (scaled by `fraction` where it is a segment's own): the smaller of the
/// chain's and the segment's; infinity when neither applies.
double segment_speed_limit(const ChainLimits& limits, std::span<const double> segment_limits, std::size_t i,
                           double fraction = 1.0) {
  double limit = limits.limits_speed() ? limits.speed_limit_mps : std::numeric_limits<double>::infinity();
  if (i < segment_limits.size() && std::isfinite(segment_limits[i]))
    limit = std::min(limit, fraction * segment_limits[i]);
  return limit;
}

/// P: over the samples of every segment, (lean^2 / L^2 - 1)^2 where the combined lean passes L (and
/// the same for the speed), with its partial derivatives for the adjoint. The partials go first to
/// the sampled derivatives (`weights`), then, only for a segment with a sample past a limit, through
/// the rows to the coefficients.
double limit_penalty(const FlatConstants& k, const Chain& chain, const ChainLimits& target,
                     std::span<const double> segment_speed_limits, const SampleRows& rows,
                     ChainFunctionGradient& partial) {
  constexpr int kFirst = 0, kSecond = kSamples, kThird = 2 * kSamples;  // row blocks of SampleMatrix
  const double g = k.gravity_mps2, to_x = k.radius_m / k.lambda1, lean_coupling = (k.lambda1 - k.lambda2) / g;
  const double inv_lean2 = 1.0 / (target.lean_limit_rad * target.lean_limit_rad);
  const std::size_t n = chain.segments.size();
  partial.d_coefficients.assign(n, {});
  partial.d_duration_s.assign(n, 0.0);
  double penalty = 0.0;
  Eigen::Matrix<double, kNumCoefficients, 2> c;
  SampleValues d, weights;
  for (std::size_t i = 0; i < n; ++i) {
    const double speed_limit = segment_speed_limit(target, segment_speed_limits, i, kPenaltyTarget);
    const bool speed = std::isfinite(speed_limit);
    const double inv_speed2 = speed ? 1.0 / (speed_limit * speed_limit) : 0.0;
    const PlanarSegment& seg = chain.segments[i];
    const double t = seg.duration_s(), t2 = t * t, t3 = t2 * t;
    // Reciprocals once per segment: the samples multiply (this loop is most of an evaluation).
    const double per_t = 1.0 / t, per_t3 = 1.0 / t3, per_g_t2 = 1.0 / (g * t2);
    for (int j = 0; j < kNumCoefficients; ++j) c(j, 0) = seg.x.coefficients[j], c(j, 1) = seg.y.coefficients[j];
    d.noalias() = rows.rows.lazyProduct(c);
    bool active = false;
    for (int m = 0; m < kSamples; ++m) {
      double lean[2], v[2];
      for (int a = 0; a < 2; ++a) {
        lean[a] = d(kSecond + m, a) * per_g_t2;
        v[a] = to_x * (d(kFirst + m, a) * per_t + lean_coupling * d(kThird + m, a) * per_t3);
      }
      const double lean_excess = (lean[0] * lean[0] + lean[1] * lean[1]) * inv_lean2 - 1.0;
      const double speed_excess = speed ? (v[0] * v[0] + v[1] * v[1]) * inv_speed2 - 1.0 : 0.0;
      if (lean_excess <= 0.0 && speed_excess <= 0.0) continue;
      if (!active) weights.setZero(), active = true;
      if (lean_excess > 0.0) {
        penalty += lean_excess * lean_excess;
        for (int a = 0; a < 2; ++a) {
          const double d_lean = 2.0 * lean_excess * 2.0 * lean[a] * inv_lean2;  // dP / d lean_a
          weights(kSecond + m, a) += d_lean * per_g_t2;
          partial.d_duration_s[i] += d_lean * (-2.0 * lean[a] * per_t);
        }
      }
      if (speed_excess > 0.0) {
        penalty += speed_excess * speed_excess;
        for (int a = 0; a < 2; ++a) {
          const double d_v = 2.0 * speed_excess * 2.0 * v[a] * inv_speed2;
          weights(kFirst + m, a) += d_v * to_x * per_t;
          weights(kThird + m, a) += d_v * to_x * lean_coupling * per_t3;
          partial.d_duration_s[i] +=
              d_v * to_x * per_t * (-d(kFirst + m, a) * per_t - 3.0 * lean_coupling * d(kThird + m, a) * per_t3);
        }
      }
    }
    if (!active) continue;
    const Eigen::Matrix<double, kNumCoefficients, 2> d_c = rows.rows.transpose().lazyProduct(weights);
    for (int a = 0; a < 2; ++a)
      for (int j = 0; j < kNumCoefficients; ++j) partial.d_coefficients[i][a][j] = d_c(j, a);
  }
  return penalty;
}

/// What the optimizer minimizes, over log-durations (which keeps them positive).
struct Objective {
  const FlatConstants* k;
  std::span<const Keyframe> keyframes;
  ChainLimits target;
  std::span<const double> segment_speed_limits;
  double weight = 0.0;
  double mu = 0.0;
  const SampleRows* rows;
  ChainSolver solver;
  ChainSolution solution;
  ChainFunctionGradient partial;
  std::vector<double> durations, penalty_gradient, crackle;
  int evaluations = 0;
  Deadline deadline;
  nlopt_opt optimizer = nullptr;  // stopped from here when the deadline passes

  double operator()(unsigned n, const double* log_durations, double* gradient) {
    ++evaluations;
    if (deadline.passed()) {
      nlopt_force_stop(optimizer);
      return HUGE_VAL;
    }
    for (unsigned i = 0; i < n; ++i) durations[i] = std::exp(log_durations[i]);
    if (solver.solve(*k, keyframes, durations, solution) != SolveStatus::kOk) return HUGE_VAL;
    const double penalty = limit_penalty(*k, solution.chain, target, segment_speed_limits, *rows, partial);
    if (gradient != nullptr) {
      crackle.resize(n);
      crackle_gradient(solution.chain, crackle);
      penalty_gradient.resize(n);
      solver.total_duration_derivative(partial, penalty_gradient);
      for (unsigned i = 0; i < n; ++i) {
        gradient[i] = durations[i] * (1.0 + weight * crackle[i] + mu * penalty_gradient[i]);
      }
    }
    return total(durations) + weight * solution.cost + mu * penalty;
  }
};

double objective_callback(unsigned n, const double* x, double* gradient, void* data) {
  return (*static_cast<Objective*>(data))(n, x, gradient);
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
    const double speed_limit = segment_speed_limit(limits, segment_speed_limits, i);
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

/// Shortens the segments that are slower than their limits require (the penalty optimizer stops
/// short of its optimum): each by half the room its own maxima leave (the whole room overshoots:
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
  const SampleRows rows;
  ChainLimits target = options.limits;
  target.lean_limit_rad *= kPenaltyTarget;
  target.speed_limit_mps *= kPenaltyTarget;
  Objective objective{&k,
                      keyframes,
                      target,
                      options.segment_speed_limits_mps,
                      0.0,
                      0.0,
                      &rows,
                      ChainSolver{},
                      {},
                      {},
                      durations,
                      {},
                      {},
                      0,
                      options.deadline,
                      nullptr};
  if (objective.solver.solve(k, keyframes, durations, objective.solution) != SolveStatus::kOk) {
    result.status = objective.solution.status;
    return result;
  }
  lengthen_past_limits(k, keyframes, options, objective.solver, durations, objective.solution);
  result.initial_durations_s = durations;
  // The weight makes the starting timing stationary under uniform scaling (sum T = 9 w J) at
  // smoothness_weight 1, so the option is relative; time is worth mu0 of penalty at the start.
  const double start_total = total(durations), start_cost = objective.solution.cost;
  objective.weight = start_cost > 0.0 ? options.smoothness_weight * start_total / (9.0 * start_cost) : 0.0;
  result.crackle_weight = objective.weight;

  const unsigned n = static_cast<unsigned>(durations.size());
  std::vector<double> x(n), lower(n), upper(n);
  for (unsigned i = 0; i < n; ++i) {
    x[i] = std::log(durations[i]);
    lower[i] = std::log(std::max(options.min_duration_s, durations[i] / kBoundFactor));
    upper[i] = std::log(durations[i] * kBoundFactor);
  }
  const std::unique_ptr<nlopt_opt_s, decltype(&nlopt_destroy)> opt(nlopt_create(NLOPT_LD_LBFGS, n), &nlopt_destroy);
  objective.optimizer = opt.get();
  nlopt_set_min_objective(opt.get(), objective_callback, &objective);
  nlopt_set_lower_bounds(opt.get(), lower.data());
  nlopt_set_upper_bounds(opt.get(), upper.data());
  // The variables are log-durations: an absolute step of x there is a share x of a duration.
  nlopt_set_xtol_abs1(opt.get(), options.relative_tolerance);
  nlopt_set_ftol_rel(opt.get(), 1e-8);
  ChainSolution solution;
  std::vector<SegmentRatio> ratios;  // of solution
  bool within = false;               // the last round's timing (x) solved, within the limits: solution is its chain
  for (int round = 0; round < kPenaltyRounds; ++round) {
    objective.mu = kFirstPenaltyWeight * start_total * std::pow(10.0, 2 * round);
    const int left = options.max_evaluations - objective.evaluations;
    if (left <= 0) break;
    nlopt_set_maxeval(opt.get(), std::max(1, left / (kPenaltyRounds - round)));
    std::vector<double> trial = x;
    double minimum = 0.0;
    const nlopt_result code = nlopt_optimize(opt.get(), trial.data(), &minimum);
    // Any failure of the optimizer keeps the last good timing.
    if (code > 0 || code == NLOPT_ROUNDOFF_LIMITED || code == NLOPT_MAXEVAL_REACHED) x = trial;
    for (unsigned i = 0; i < n; ++i) durations[i] = std::exp(x[i]);
    within = false;
    if (objective.solver.solve(k, keyframes, durations, solution) != SolveStatus::kOk) break;
    ratios = segment_ratios(k, solution.chain, options.limits, options.segment_speed_limits_mps);
    within = limit_ratio(ratios) <= 1.0;
    if (within) break;
  }
  result.evaluations = objective.evaluations;
  if (options.deadline.passed()) {
    result.status = SolveStatus::kDeadlinePassed;
    return result;
  }
  for (unsigned i = 0; i < n; ++i) durations[i] = std::exp(x[i]);
  if (options.shorten_to_limits && within && !options.deadline.passed())
    tighten(k, keyframes, options, objective.solver, durations, solution, ratios);
  // The limits are the optimizer's; should the exact maxima still pass them (the penalty samples
  // each segment), a uniform stretch of at most a few per cent settles it: first for the segments'
  // own speed limits (a speed falls about as 1/T), then, exactly, for the chain's.
  // Stretching cannot lower a speed the keyframes pin, so it stops when it stops helping, and it
  // never passes kMaxUniformStretch (once, 8 such rounds multiplied a chain's time by a million);
  // the caller sees the limits still passed and handles the interval.
  constexpr double kMaxUniformStretch = 2.0;
  double factor = 1.0, previous_over = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt < 8 && !options.segment_speed_limits_mps.empty(); ++attempt) {
    std::vector<double> scaled = durations;
    for (double& d : scaled) d *= factor;
    if (objective.solver.solve(k, keyframes, scaled, solution) != SolveStatus::kOk) break;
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
