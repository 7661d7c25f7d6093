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
  auto measure = [&](const ChainSolution& s) {
    double ratio = max_combined_lean_rad(s.chain, k.gravity_mps2) / limits.lean_limit_rad;
    if (limit_speed) ratio = std::max(ratio, max_speed_mps(s.chain, k) / limits.speed_limit_mps);
    return ratio;
  };
  auto finish = [&](ChainSolution s, double factor) {
    result.status = SolveStatus::kOk;
    result.max_lean_rad = max_combined_lean_rad(s.chain, k.gravity_mps2);
    result.max_speed_mps = max_speed_mps(s.chain, k);
    result.chain = std::move(s.chain);
    result.cost = s.cost;
    result.stretch_factor = factor;
    return result;
  };

  ChainSolution first = solve_chain(k, keyframes, durations_s);
  if (first.status != SolveStatus::kOk) {
    result.status = first.status;
    return result;
  }
  const double first_ratio = measure(first);
  if (first_ratio <= 1.0) return finish(std::move(first), 1.0);
  if (keyframes_exceed_limits(keyframes, limits)) {
    result.status = SolveStatus::kLeanLimitUnreachable;
    return result;
  }

  std::vector<double> scaled(durations_s.begin(), durations_s.end());
  ChainSolution best;
  double best_scale = 0.0;
  auto trial = [&](double scale) {
    for (std::size_t i = 0; i < scaled.size(); ++i) scaled[i] = durations_s[i] * scale;
    ChainSolution s = solve_chain(k, keyframes, scaled);
    if (s.status != SolveStatus::kOk) return ScaleTrial{s.status, 0.0};
    const double ratio = measure(s);
    if (ratio <= 1.0 && (best_scale == 0.0 || scale < best_scale)) best = std::move(s), best_scale = scale;
    return ScaleTrial{SolveStatus::kOk, ratio};
  };
  const ScaleSearch search = find_shortest_scale(trial, first_ratio);
  if (search.status != SolveStatus::kOk) {
    result.status = search.status;
    return result;
  }
  return finish(std::move(best), best_scale);
}

}  // namespace flatnav
