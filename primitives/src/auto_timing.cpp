#include "flatnav/primitives/auto_timing.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace flatnav {
namespace {

// Of the nonic smoothstep p(s) (rest to rest from 0 to 1): max |p'| and max |p''|.
constexpr double kSmoothstepMaxSlope = 315.0 / 128.0;
double smoothstep_max_curvature() {
  double best = 0.0;
  for (int i = 0; i <= 2000; ++i) {
    const double s = i / 2000.0;
    const double p2 = s * s * s * (2520 + s * (-12600 + s * (22680 + s * (-17640 + s * 5040))));
    best = std::max(best, std::abs(p2));
  }
  return best;
}

constexpr int kEnforcementRounds = 10;
constexpr double kRunaway = 3.0;  // per-segment stretching gave up past this many times the optimized total
constexpr double kBoundFactor = 5.0;  // durations may move this far from the starting point (keeps the chain well conditioned)

bool has_positions(std::span<const Keyframe> keyframes) {
  for (const Keyframe& kf : keyframes) {
    for (const KeyframeAxis& a : kf.axes) {
      if (!a.x_m || !std::isfinite(*a.x_m)) return false;
    }
  }
  return true;
}

bool valid_options(const AutoTimingOptions& o) {
  return std::isfinite(o.limits.lean_limit_rad) && o.limits.lean_limit_rad > 0.0 &&
         std::isfinite(o.smoothness_weight) && o.smoothness_weight >= 0.0 && o.max_evaluations > 0 &&
         std::isfinite(o.min_duration_s) && o.min_duration_s > 0.0;
}

bool limit_speed(const ChainLimits& limits) {
  return std::isfinite(limits.speed_limit_mps) && limits.speed_limit_mps > 0.0;
}

/// What the optimizer minimizes, over log-durations (which keeps them positive).
struct Objective {
  const FlatConstants* k;
  std::span<const Keyframe> keyframes;
  double weight;
  ChainSolver solver;
  ChainSolution solution;
  std::vector<double> durations;
  int evaluations = 0;

  double operator()(unsigned n, const double* log_durations, double* gradient) {
    ++evaluations;
    for (unsigned i = 0; i < n; ++i) durations[i] = std::exp(log_durations[i]);
    if (solver.solve(*k, keyframes, durations, solution) != SolveStatus::kOk) return HUGE_VAL;
    double total_time = 0.0;
    for (double d : durations) total_time += d;
    if (gradient != nullptr) {
      const std::vector<double> crackle = crackle_gradient(solution.chain);
      for (unsigned i = 0; i < n; ++i) gradient[i] = durations[i] * (1.0 + weight * crackle[i]);
    }
    return total_time + weight * solution.cost;
  }
};

double objective_callback(unsigned n, const double* x, double* gradient, void* data) {
  return (*static_cast<Objective*>(data))(n, x, gradient);
}

/// Stretches every segment that breaks a limit; true when none does.
bool stretch_violating_segments(const FlatConstants& k, const Chain& chain, const ChainLimits& limits,
                                std::vector<double>& durations) {
  bool all_within = true;
  for (std::size_t i = 0; i < chain.segments.size(); ++i) {
    const double lean = max_combined_lean_rad(chain.segments[i], k.gravity_mps2) / limits.lean_limit_rad;
    const double speed = limit_speed(limits) ? max_speed_mps(chain.segments[i], k) / limits.speed_limit_mps : 0.0;
    if (lean <= 1.0 && speed <= 1.0) continue;
    all_within = false;
    // The lean falls about as T^-2, the speed as T^-1.
    const double factor = std::min(1.5, std::max(std::sqrt(std::max(lean, 1.0)), std::max(speed, 1.0)));
    durations[i] *= factor * 1.01;
  }
  return all_within;
}

}  // namespace

std::vector<double> rest_to_rest_durations(const FlatConstants& k, std::span<const Keyframe> keyframes,
                                           const AutoTimingOptions& options) {
  const double curvature = smoothstep_max_curvature();
  std::vector<double> durations;
  for (std::size_t i = 1; i < keyframes.size(); ++i) {
    const double dx = *keyframes[i].axes[0].x_m - *keyframes[i - 1].axes[0].x_m;
    const double dy = *keyframes[i].axes[1].x_m - *keyframes[i - 1].axes[1].x_m;
    const double distance = std::hypot(dx, dy);
    // Rest to rest, S = (lambda1 / r) x, so the lean peaks at (lambda1/r) d max|p''| / (g T^2).
    const double for_lean =
        std::sqrt(k.lambda1 / k.radius_m * distance * curvature / (k.gravity_mps2 * options.limits.lean_limit_rad));
    const double for_speed =
        limit_speed(options.limits) ? kSmoothstepMaxSlope * distance / options.limits.speed_limit_mps : 0.0;
    durations.push_back(std::max({for_lean, for_speed, options.min_duration_s}));
  }
  return durations;
}

AutoTimingResult auto_time_chain(const FlatConstants& k, std::span<const Keyframe> keyframes,
                                 const AutoTimingOptions& options) {
  AutoTimingResult result;
  if (keyframes.size() < 2 || !has_positions(keyframes) || !valid_options(options)) return result;
  if (keyframes_exceed_limits(keyframes, options.limits)) {
    result.status = SolveStatus::kLeanLimitUnreachable;
    return result;
  }
  std::vector<double> durations = rest_to_rest_durations(k, keyframes, options);
  const ChainSolution initial = solve_chain(k, keyframes, durations);
  if (initial.status != SolveStatus::kOk) {
    result.status = initial.status;
    return result;
  }

  // Stage 1: time against smoothness. The weight makes the initial timing stationary
  // under uniform scaling (sum T = 9 w J), so `smoothness_weight` is relative.
  double total = 0.0;
  for (double d : durations) total += d;
  const double weight = initial.cost > 0.0 ? options.smoothness_weight * total / (9.0 * initial.cost) : 0.0;
  const unsigned n = static_cast<unsigned>(durations.size());
  Objective objective{&k, keyframes, weight, ChainSolver{}, {}, durations};
  std::vector<double> x(n), lower(n), upper(n);
  for (unsigned i = 0; i < n; ++i) {
    x[i] = std::log(durations[i]);
    lower[i] = std::log(std::max(options.min_duration_s, durations[i] / kBoundFactor));
    upper[i] = std::log(durations[i] * kBoundFactor);
  }
  const std::unique_ptr<nlopt_opt_s, decltype(&nlopt_destroy)> opt(nlopt_create(NLOPT_LD_LBFGS, n), &nlopt_destroy);
  nlopt_set_min_objective(opt.get(), objective_callback, &objective);
  nlopt_set_lower_bounds(opt.get(), lower.data());
  nlopt_set_upper_bounds(opt.get(), upper.data());
  nlopt_set_xtol_rel(opt.get(), 1e-5);
  nlopt_set_ftol_rel(opt.get(), 1e-10);
  nlopt_set_maxeval(opt.get(), options.max_evaluations);
  double minimum = 0.0;
  const nlopt_result code = nlopt_optimize(opt.get(), x.data(), &minimum);
  result.evaluations = objective.evaluations;
  // Any failure of the optimizer leaves the (feasible) starting timing in place.
  if (code > 0 || code == NLOPT_ROUNDOFF_LIMITED) {
    for (unsigned i = 0; i < n; ++i) durations[i] = std::exp(x[i]);
  }
  result.unconstrained_durations_s = durations;

  // Stage 2: the limits. Stretching single segments usually fixes them cheaply, but it can run away
  // (a segment's neighbours share its end velocities); then the whole chain is stretched instead.
  const std::vector<double> optimized = durations;
  double optimized_total = 0.0;
  for (double d : optimized) optimized_total += d;
  ChainSolver solver;
  ChainSolution solution;
  for (int round = 0; round < kEnforcementRounds; ++round) {
    double total = 0.0;
    for (double d : durations) total += d;
    if (total > kRunaway * optimized_total || solver.solve(k, keyframes, durations, solution) != SolveStatus::kOk) {
      durations = optimized;
      break;
    }
    if (stretch_violating_segments(k, solution.chain, options.limits, durations)) break;
  }
  const ChainStretch stretched = stretch_chain(k, keyframes, durations, options.limits);
  if (stretched.status != SolveStatus::kOk) {
    result.status = stretched.status;
    return result;
  }
  for (double& d : durations) d *= stretched.stretch_factor;
  result.status = SolveStatus::kOk;
  result.solution = stretched.solution;
  result.durations_s = durations;
  result.max_lean_rad = stretched.max_lean_rad;
  result.max_speed_mps = stretched.max_speed_mps;
  return result;
}

}  // namespace flatnav
