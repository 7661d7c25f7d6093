#include "flatnav/primitives/time_scaling.hpp"

#include <cmath>

#include "scale_search.hpp"

namespace flatnav {
namespace {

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

bool is_rest_to_rest(const PlanarProblem& problem) {
  return axis_is_rest_to_rest(problem.x) && axis_is_rest_to_rest(problem.y);
}

StretchResult stretch_by_search(const FlatConstants& k, const PlanarProblem& problem, double duration_s,
                                double lean_limit_rad) {
  if (!valid_arguments(duration_s, lean_limit_rad)) return {};
  const Trial first = try_duration(k, problem, duration_s);
  if (first.status != SolveStatus::kOk || first.max_lean_rad <= lean_limit_rad) return to_result(first, duration_s);
  if (fixed_boundary_lean_rad(problem) > lean_limit_rad) return {SolveStatus::kLeanLimitUnreachable, {}, 1.0, 0.0};

  Trial best = first;  // the shortest feasible trial seen
  auto trial = [&](double scale) {
    const Trial t = try_duration(k, problem, duration_s * scale);
    if (t.status == SolveStatus::kOk && t.max_lean_rad <= lean_limit_rad &&
        (best.max_lean_rad > lean_limit_rad || t.segment.duration_s() < best.segment.duration_s())) {
      best = t;
    }
    return ScaleTrial{t.status, t.max_lean_rad / lean_limit_rad};
  };
  const ScaleSearch search = find_shortest_scale(trial, first.max_lean_rad / lean_limit_rad);
  if (search.status != SolveStatus::kOk) return {search.status, {}, 1.0, 0.0};
  return to_result(best, duration_s);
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

StretchResult stretch_to_limits(const FlatConstants& k, const PlanarProblem& problem, double duration_s,
                                double lean_limit_rad, double speed_limit_mps) {
  if (!(speed_limit_mps > 0.0)) return {};
  const StretchResult lean = stretch_to_lean_limit(k, problem, duration_s, lean_limit_rad);
  if (lean.status != SolveStatus::kOk) return lean;
  const double speed_ratio = max_speed_mps(lean.segment, k) / speed_limit_mps;
  if (speed_ratio <= 1.0) return lean;
  // Scales from the lean-stretched duration: the lean only falls further, the speed as about 1 / scale.
  const double base_s = lean.segment.duration_s();
  const bool exact = is_rest_to_rest(problem);
  StretchResult best{SolveStatus::kLeanLimitUnreachable, {}, 1.0, 0.0};
  auto trial = [&](double scale) {
    const double t_s = base_s * scale;
    PlanarSegment segment = retimed(lean.segment, t_s);
    // Retimed exactly, the lean falls as scale^-2 from what already kept the limit.
    double lean_rad = lean.max_lean_rad / (scale * scale);
    if (!exact) {
      const PlanarSolution solved = solve_planar(k, problem, t_s);
      if (solved.status != SolveStatus::kOk) return ScaleTrial{solved.status, 0.0};
      segment = solved.segment;
      lean_rad = max_combined_lean_rad(segment, k.gravity_mps2);
    }
    const double ratio = std::max(lean_rad / lean_limit_rad, max_speed_mps(segment, k) / speed_limit_mps);
    if (ratio <= 1.0 && (best.status != SolveStatus::kOk || t_s < best.segment.duration_s())) {
      best = {SolveStatus::kOk, segment, t_s / duration_s, lean_rad};
    }
    return ScaleTrial{SolveStatus::kOk, ratio};
  };
  const ScaleSearch search = find_shortest_scale(trial, speed_ratio);
  if (search.status != SolveStatus::kOk) return {search.status, {}, 1.0, 0.0};
  return best;
}

}  // namespace flatnav
