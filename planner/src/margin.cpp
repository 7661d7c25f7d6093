#include "flatnav/planner/margin.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "flatnav/maps/collision.hpp"

namespace flatnav {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kScanStep_s = 0.01;

double elapsed_ms(Clock::time_point since) {
  return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
}

/// A bound on the footprint's speed over the whole chain (its gap to the obstacles changes no faster).
double chain_speed_bound_mps(const FlatConstants& k, const Chain& chain) {
  double bound = 0.0;
  for (const PlanarSegment& segment : chain.segments) bound = std::max(bound, speed_bound_mps(segment, k));
  return bound;
}

/// Start and goal in one component of the map's footprint grid: a path for its footprint may exist.
bool joined(const PlanningMap& map, const PlanningProblem& problem) {
  const int from = map.component(problem.start.x.x_m, problem.start.y.x_m);
  return from != 0 && from == map.component(problem.goal.position_m[0], problem.goal.position_m[1]);
}

}  // namespace

MarginReport margin_report(const FlatConstants& k, const ClearanceField& field, double footprint_radius_m,
                           const Chain& chain, double margin_m, bool kept) {
  // Exact when below `below_m`, else at least about it: the query is asked a little farther, so that a
  // point no nearer than below_m never reads as nearer by a rounding.
  const auto gap_at = [&](double t_s, double below_m) {
    const PlanarState s = chain.state(k, t_s);
    return field.clearance_m(s.x.x_m, s.y.x_m, below_m + footprint_radius_m + 1e-9) - footprint_radius_m;
  };
  const double t0 = chain.start_time_s, t1 = chain.end_time_s();
  const PlanarState first = chain.state(k, t0);
  double best_t = t0;
  double best_m = gap_at(t0, field.clearance_upper_bound_m(first.x.x_m, first.y.x_m) + field.resolution_m());
  // Every kScanStep_s (about a centimetre of travel), the exact gap where the cheap bound allows a smaller one.
  // The gap changes no faster than the footprint moves: after an instant whose gap is at least g, the
  // instants within (g - best) / speed bound cannot be tighter than the best, and are passed over.
  const int steps = std::max(1, static_cast<int>(std::ceil((t1 - t0) / kScanStep_s)));
  const double sample_travel_m = std::max(chain_speed_bound_mps(k, chain), 1e-9) * (t1 - t0) / steps;
  for (int i = 1; i <= steps;) {
    const double t = t0 + (t1 - t0) * i / steps;
    const PlanarState s = chain.state(k, t);
    double g = field.clearance_lower_bound_m(s.x.x_m, s.y.x_m) - footprint_radius_m;  // at most the gap
    if (g < best_m) {
      g = gap_at(t, best_m);  // exact below best_m, else at most the gap
      if (g < best_m) best_m = g, best_t = t;
    }
    const double passed_over = std::floor((g - best_m) / sample_travel_m);
    i += passed_over >= 1.0 ? static_cast<int>(std::min(passed_over, double(steps))) : 1;
  }
  // Refined between the neighbouring instants by golden-section search (the gap is smooth there), each
  // step keeping one of its two inner instants, to a microsecond (a micrometre of travel).
  constexpr double kGolden = 0.6180339887498949;
  constexpr double kRefined_s = 1e-6;
  constexpr int kMostSteps = 64;  // where the clock is so large that its doubles are farther apart
  const double search_m = best_m + field.resolution_m();
  const auto gap_near_best = [&](double t_s) {
    const double g = gap_at(t_s, search_m);
    if (g < best_m) best_m = g, best_t = t_s;
    return g;
  };
  double lo = std::max(t0, best_t - (t1 - t0) / steps), hi = std::min(t1, best_t + (t1 - t0) / steps);
  double a = hi - kGolden * (hi - lo), b = lo + kGolden * (hi - lo);
  double ga = gap_near_best(a), gb = gap_near_best(b);
  for (int step = 0; step < kMostSteps && hi - lo > kRefined_s; ++step) {
    if (ga < gb) {
      hi = b, b = a, gb = ga;
      a = hi - kGolden * (hi - lo), ga = gap_near_best(a);
    } else {
      lo = a, a = b, ga = gb;
      b = lo + kGolden * (hi - lo), gb = gap_near_best(b);
    }
  }
  const PlanarState at = chain.state(k, best_t);
  return MarginReport{margin_m, kept, best_m, best_t - t0, {at.x.x_m, at.y.x_m}};
}

MarginPlan plan_keeping_margin(const FlatConstants& k, const PlanningProblem& problem, double margin_m,
                               const PlanningMap& grown, const std::function<const PlanningMap&()>& plain,
                               const std::function<PlanResult(const PlanningMap&, const PlanningProblem&)>& plan_on) {
  const auto begin = Clock::now();
  double attempts_ms = 0.0;
  const bool try_grown = margin_m > 0.0 && problem.validate().valid() && joined(grown, problem);
  MarginPlan out;
  if (try_grown) out.plan = plan_on(grown, problem), attempts_ms = out.plan.planning_time_ms;
  const bool kept = try_grown && out.plan.ok();
  if (!kept) {
    PlanningProblem rest = problem;  // the budget is the whole query's: what the first attempt left of it
    if (try_grown)
      rest.termination.time_budget_ms = std::max(0.0, problem.termination.time_budget_ms - elapsed_ms(begin));
    out.plan = plan_on(plain(), rest);
    attempts_ms += out.plan.planning_time_ms;
  }
  out.plan.planning_time_ms = attempts_ms;
  out.margin.margin_m = std::max(0.0, margin_m), out.margin.kept = kept;
  if (out.plan.ok()) {
    const double radius_m = grown.footprint_radius_m() - std::max(0.0, margin_m);
    out.margin = margin_report(k, grown.field(), radius_m, out.plan.chain, out.margin.margin_m, kept);
    out.plan.min_clearance_m = out.margin.tightest_gap_m;
  }
  return out;
}

}  // namespace flatnav
