#include "flatnav/primitives/time_scaling.hpp"

#include <algorithm>
#include <cmath>

namespace flatnav {
namespace {

constexpr int kLeanSamples = 48;
constexpr int kGoldenIterations = 30;
// Bisection stops when the bracket is this tight: the result is within 0.5% of the shortest.
constexpr double kBracketRatio = 1.005;
constexpr double kMaxStretch = 1e4;
// Probing this little above the estimate lands on the feasible side when the estimate is good.
constexpr double kProbeAbove = 1.001;

/// The lean of both axes as polynomials in unit time: d^2 S / ds^2, degree 7.
struct LeanPolynomials {
  double x[8];
  double y[8];

  explicit LeanPolynomials(const PlanarSegment& p) {
    for (int k = 0; k < 8; ++k) {
      x[k] = p.x.coefficients[k + 2] * (k + 2) * (k + 1);
      y[k] = p.y.coefficients[k + 2] * (k + 2) * (k + 1);
    }
  }

  /// Squared combined lean at unit time s, up to the factor (g T^2)^-2.
  double squared(double s) const {
    double ax = x[7], ay = y[7];
    for (int k = 6; k >= 0; --k) ax = ax * s + x[k], ay = ay * s + y[k];
    return ax * ax + ay * ay;
  }
};

double golden_maximum(const LeanPolynomials& p, double lo, double hi) {
  constexpr double kInvPhi = 0.6180339887498949;
  double a = lo, b = hi;
  double c = b - kInvPhi * (b - a), d = a + kInvPhi * (b - a);
  double fc = p.squared(c), fd = p.squared(d);
  for (int i = 0; i < kGoldenIterations; ++i) {
    if (fc > fd) {
      b = d, d = c, fd = fc;
      c = b - kInvPhi * (b - a);
      fc = p.squared(c);
    } else {
      a = c, c = d, fc = fd;
      d = a + kInvPhi * (b - a);
      fd = p.squared(d);
    }
  }
  return std::max(fc, fd);
}

/// A lower bound on the combined lean that any duration must reach: fixed leans at either end.
double fixed_boundary_lean_rad(const PlanarProblem& problem) {
  double worst = 0.0;
  for (double s : {0.0, 1.0}) {
    const double lx = problem.x.fixes(Quantity::kLean, s) ? problem.x.value_of(Quantity::kLean, s) : 0.0;
    const double ly = problem.y.fixes(Quantity::kLean, s) ? problem.y.value_of(Quantity::kLean, s) : 0.0;
    worst = std::max(worst, std::hypot(lx, ly));
  }
  return worst;
}

bool axis_is_rest_to_rest(const AxisProblem& axis) {
  for (double s : {0.0, 1.0}) {
    if (!axis.fixes(Quantity::kPosition, s)) return false;
    for (Quantity q : {Quantity::kVelocity, Quantity::kLean, Quantity::kLeanRate, Quantity::kLeanAccel}) {
      if (!axis.fixes(q, s) || axis.value_of(q, s) != 0.0) return false;
    }
  }
  // Any further condition might not survive time scaling.
  return axis.size() == 10;
}

struct Sample {
  double duration_s;
  double max_lean_rad;
};

/// Where the line through (log T, log lean) of both samples meets the limit.
double secant_duration(const Sample& lo, const Sample& hi, double limit_rad) {
  const double x0 = std::log(lo.duration_s), x1 = std::log(hi.duration_s);
  const double f0 = std::log(lo.max_lean_rad / limit_rad), f1 = std::log(hi.max_lean_rad / limit_rad);
  if (!(f0 > f1)) return std::sqrt(lo.duration_s * hi.duration_s);
  return std::exp(x0 + (x1 - x0) * f0 / (f0 - f1));
}

struct Trial {
  SolveStatus status;
  PlanarSegment segment;
  double max_lean_rad;
};

Trial try_duration(const FlatConstants& k, const PlanarProblem& problem, double duration_s) {
  const PlanarSolution solution = solve_planar(k, problem, duration_s);
  if (solution.status != SolveStatus::kOk) return {solution.status, {}, 0.0};
  return {SolveStatus::kOk, solution.segment, max_combined_lean_rad(solution.segment, k.gravity_mps2)};
}

StretchResult to_result(const Trial& trial, double requested_s) {
  return {trial.status, trial.segment, trial.segment.duration_s() / requested_s, trial.max_lean_rad};
}

bool valid_arguments(double duration_s, double lean_limit_rad) {
  return std::isfinite(duration_s) && duration_s > 0.0 && std::isfinite(lean_limit_rad) && lean_limit_rad > 0.0;
}

}  // namespace

double max_combined_lean_rad(const PlanarSegment& segment, double gravity_mps2) {
  const LeanPolynomials lean(segment);
  double samples[kLeanSamples];
  for (int i = 0; i < kLeanSamples; ++i) samples[i] = lean.squared(double(i) / (kLeanSamples - 1));
  double best = std::max(samples[0], samples[kLeanSamples - 1]);
  const double step = 1.0 / (kLeanSamples - 1);
  for (int i = 1; i < kLeanSamples - 1; ++i) {
    if (samples[i] >= samples[i - 1] && samples[i] >= samples[i + 1]) {
      best = std::max(best, golden_maximum(lean, (i - 1) * step, (i + 1) * step));
    }
  }
  const double t = segment.duration_s();
  return std::sqrt(best) / (gravity_mps2 * t * t);
}

bool is_rest_to_rest(const PlanarProblem& problem) {
  return axis_is_rest_to_rest(problem.x) && axis_is_rest_to_rest(problem.y);
}

StretchResult stretch_by_search(const FlatConstants& k, const PlanarProblem& problem, double duration_s,
                                double lean_limit_rad) {
  if (!valid_arguments(duration_s, lean_limit_rad)) return {};
  const Trial first = try_duration(k, problem, duration_s);
  if (first.status != SolveStatus::kOk || first.max_lean_rad <= lean_limit_rad) return to_result(first, duration_s);
  if (fixed_boundary_lean_rad(problem) > lean_limit_rad) return {SolveStatus::kLeanLimitUnreachable, {}, 1.0, 0.0};

  // Bracket: lean falls roughly as T^-2, so start from that guess and double until feasible.
  Sample lo{duration_s, first.max_lean_rad};
  double guess = duration_s * std::max(1.01, std::sqrt(first.max_lean_rad / lean_limit_rad));
  Trial feasible = try_duration(k, problem, guess);
  while (feasible.status == SolveStatus::kOk && feasible.max_lean_rad > lean_limit_rad) {
    lo = {guess, feasible.max_lean_rad};
    guess *= 2.0;
    if (guess > kMaxStretch * duration_s) return {SolveStatus::kLeanLimitUnreachable, {}, 1.0, 0.0};
    feasible = try_duration(k, problem, guess);
  }
  if (feasible.status != SolveStatus::kOk) return to_result(feasible, duration_s);
  Sample hi{guess, feasible.max_lean_rad};

  // Shrink the bracket with secant steps on log(lean) against log(T), probing just
  // above the estimate and then one bracket-width below it.
  while (hi.duration_s / lo.duration_s > kBracketRatio) {
    const double estimate = secant_duration(lo, hi, lean_limit_rad);
    double probe = std::clamp(estimate * kProbeAbove, lo.duration_s * kProbeAbove, hi.duration_s / kProbeAbove);
    if (probe <= lo.duration_s || probe >= hi.duration_s) probe = std::sqrt(lo.duration_s * hi.duration_s);
    for (int side = 0; side < 2 && hi.duration_s / lo.duration_s > kBracketRatio; ++side) {
      const Trial trial = try_duration(k, problem, probe);
      if (trial.status != SolveStatus::kOk) return to_result(trial, duration_s);
      if (trial.max_lean_rad <= lean_limit_rad) {
        hi = {probe, trial.max_lean_rad};
        feasible = trial;
        probe = std::max(lo.duration_s * kProbeAbove, probe / kBracketRatio * kProbeAbove);
      } else {
        lo = {probe, trial.max_lean_rad};
        break;
      }
    }
  }
  return to_result(feasible, duration_s);
}

StretchResult stretch_to_lean_limit(const FlatConstants& k, const PlanarProblem& problem, double duration_s,
                                    double lean_limit_rad) {
  if (!is_rest_to_rest(problem)) return stretch_by_search(k, problem, duration_s, lean_limit_rad);
  if (!valid_arguments(duration_s, lean_limit_rad)) return {};
  const Trial first = try_duration(k, problem, duration_s);
  if (first.status != SolveStatus::kOk || first.max_lean_rad <= lean_limit_rad) return to_result(first, duration_s);
  // Rest to rest: the lean (S'') scales exactly as T^-2 and the boundary values stay zero.
  const double stretched_s = duration_s * std::sqrt(first.max_lean_rad / lean_limit_rad);
  const PlanarSegment segment = retimed(first.segment, stretched_s);
  return {SolveStatus::kOk, segment, stretched_s / duration_s, max_combined_lean_rad(segment, k.gravity_mps2)};
}

}  // namespace flatnav
