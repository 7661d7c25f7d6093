// A chain against its limits: the largest combined lean and speed, keyframes no timing can bring
// within the limits, and the common stretch of all durations that keeps the chain within them.
#include <algorithm>
#include <cmath>

#include "flatnav/primitives/chain.hpp"
#include "scale_search.hpp"

namespace flatnav {

double max_combined_lean_rad(const Chain& chain, double gravity_mps2) {
  double worst = 0.0;
  for (const PlanarSegment& s : chain.segments) worst = std::max(worst, max_combined_lean_rad(s, gravity_mps2));
  return worst;
}

double max_speed_mps(const Chain& chain, const FlatConstants& k) {
  double worst = 0.0;
  for (const PlanarSegment& s : chain.segments) worst = std::max(worst, max_speed_mps(s, k));
  return worst;
}

bool keyframes_exceed_limits(std::span<const Keyframe> keyframes, const ChainLimits& limits) {
  const bool limit_speed = limits.limits_speed();
  for (const Keyframe& kf : keyframes) {
    const double lean = std::hypot(kf.axes[0].lean_rad.value_or(0.0), kf.axes[1].lean_rad.value_or(0.0));
    const double speed = std::hypot(kf.axes[0].v_mps.value_or(0.0), kf.axes[1].v_mps.value_or(0.0));
    if (lean > limits.lean_limit_rad || (limit_speed && speed > limits.speed_limit_mps)) return true;
  }
  return false;
}

ChainStretch stretch_chain(const FlatConstants& k, std::span<const Keyframe> keyframes,
                           std::span<const double> durations_s, const ChainLimits& limits) {
  ChainStretch result;
  if (!std::isfinite(limits.lean_limit_rad) || limits.lean_limit_rad <= 0.0) return result;
  const bool limit_speed = limits.limits_speed();
  // A solved chain with its maxima over the limits, each measured once: the chain kept reports them.
  struct Measured {
    ChainSolution solution;
    double max_lean_rad = 0.0, max_speed_mps = 0.0;  // the speed only when it is limited
    double ratio = 0.0;                              // the worst maximum over its limit
  };
  auto measure = [&](ChainSolution s) {
    Measured m{std::move(s)};
    m.max_lean_rad = max_combined_lean_rad(m.solution.chain, k.gravity_mps2);
    m.ratio = m.max_lean_rad / limits.lean_limit_rad;
    if (limit_speed) {
      m.max_speed_mps = max_speed_mps(m.solution.chain, k);
      m.ratio = std::max(m.ratio, m.max_speed_mps / limits.speed_limit_mps);
    }
    return m;
  };
  auto finish = [&](Measured m, double factor) {
    result.status = SolveStatus::kOk;
    result.max_lean_rad = m.max_lean_rad;
    result.max_speed_mps = limit_speed ? m.max_speed_mps : max_speed_mps(m.solution.chain, k);
    result.chain = std::move(m.solution.chain);
    result.cost = m.solution.cost;
    result.stretch_factor = factor;
    return result;
  };

  ChainSolution first_solution = solve_chain(k, keyframes, durations_s);
  if (first_solution.status != SolveStatus::kOk) {
    result.status = first_solution.status;
    return result;
  }
  Measured first = measure(std::move(first_solution));
  if (first.ratio <= 1.0) return finish(std::move(first), 1.0);
  if (keyframes_exceed_limits(keyframes, limits)) {
    result.status = SolveStatus::kLeanLimitUnreachable;
    return result;
  }

  std::vector<double> scaled(durations_s.begin(), durations_s.end());
  Measured best;
  double best_scale = 0.0;
  auto trial = [&](double scale) {
    for (std::size_t i = 0; i < scaled.size(); ++i) scaled[i] = durations_s[i] * scale;
    ChainSolution s = solve_chain(k, keyframes, scaled);
    if (s.status != SolveStatus::kOk) return ScaleTrial{s.status, 0.0};
    Measured m = measure(std::move(s));
    const double ratio = m.ratio;
    if (ratio <= 1.0 && (best_scale == 0.0 || scale < best_scale)) best = std::move(m), best_scale = scale;
    return ScaleTrial{SolveStatus::kOk, ratio};
  };
  const ScaleSearch search = find_shortest_scale(trial, first.ratio);
  if (search.status != SolveStatus::kOk) {
    result.status = search.status;
    return result;
  }
  return finish(std::move(best), best_scale);
}

}  // namespace flatnav
