#include "flatnav/planner/time_optimal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace flatnav {
namespace {

constexpr double kSlow_mps = 1e-3;

/// The accelerations along the path (s'') that keep both axes within `accel` at squared speed u:
/// a_j = tangent_j s'' + curvature_j u. Empty (lo > hi) when none does.
std::array<double, 2> feasible_accel(const PathPoint& p, double u, double accel) {
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  for (int j = 0; j < 2; ++j) {
    const double t = p.tangent[j], c = p.curvature_per_m[j] * u;
    if (std::abs(t) < 1e-12) {
      if (std::abs(c) > accel) return {1.0, -1.0};
      continue;
    }
    const double a = (-accel - c) / t, b = (accel - c) / t;
    lo = std::max(lo, std::min(a, b)), hi = std::min(hi, std::max(a, b));
  }
  return {lo, hi};
}

/// The largest u in [0, top] with pred(u), pred holding on an interval from 0 (bisection).
template <class Pred>
double largest(double top, const Pred& pred) {
  if (pred(top)) return top;
  double lo = 0.0, hi = top;
  for (int i = 0; i < 50; ++i) (pred(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
  return lo;
}

}  // namespace

std::vector<PathPoint> path_of(const FlatConstants& k, const Chain& chain, double dt_s) {
  std::vector<PathPoint> path;
  if (!(dt_s > 0.0)) return path;
  const double t0 = chain.start_time_s, t1 = chain.end_time_s(), h = 1e-4;
  const int steps = std::max(1, static_cast<int>(std::ceil((t1 - t0) / dt_s)));
  std::size_t slow_from = 0;  // the first of the slow points since the last fast one
  for (int i = 0; i <= steps; ++i) {
    const double t = t0 + (t1 - t0) * i / steps;
    const PlanarState s = chain.state(k, t);
    const double vx = s.x.v_mps, vy = s.y.v_mps, speed = std::hypot(vx, vy);
    PathPoint p;
    p.position_m = {s.x.x_m, s.y.x_m};
    path.push_back(p);
    if (speed < kSlow_mps) continue;
    const PlanarState before = chain.state(k, std::max(t0, t - h)), after = chain.state(k, std::min(t1, t + h));
    const double span = std::min(t1, t + h) - std::max(t0, t - h);
    const double ax = (after.x.v_mps - before.x.v_mps) / span, ay = (after.y.v_mps - before.y.v_mps) / span;
    PathPoint& here = path.back();
    here.tangent = {vx / speed, vy / speed};
    const double along = ax * here.tangent[0] + ay * here.tangent[1];
    here.curvature_per_m = {(ax - along * here.tangent[0]) / (speed * speed),
                            (ay - along * here.tangent[1]) / (speed * speed)};
    const std::size_t j = path.size() - 1;
    // Travel turned back since the last fast point: a cusp just before this one.
    if (slow_from > 0) {
      const auto& last = path[slow_from - 1].tangent;
      if (last[0] * here.tangent[0] + last[1] * here.tangent[1] < 0.0) path[j - 1].cusp = true;
    }
    for (std::size_t m = slow_from; m < j; ++m)
      path[m].tangent = here.tangent, path[m].curvature_per_m = here.curvature_per_m;
    slow_from = j + 1;
  }
  for (std::size_t m = slow_from; m < path.size() && slow_from > 0; ++m)  // slow to the end: the last geometry
    path[m].tangent = path[slow_from - 1].tangent, path[m].curvature_per_m = path[slow_from - 1].curvature_per_m;
  return path;
}

PathTiming time_optimal_timing(std::span<const PathPoint> path, const PathTimingLimits& limits) {
  PathTiming out;
  const std::size_t n = path.size();
  if (n < 2) return out;
  std::vector<double> ds(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    ds[i] = std::hypot(path[i + 1].position_m[0] - path[i].position_m[0],
                       path[i + 1].position_m[1] - path[i].position_m[1]);
    out.length_m += ds[i];
  }
  // The speed each point allows: the largest u = v^2 at which some acceleration keeps both axes in.
  std::vector<double> u(n);
  for (std::size_t i = 0; i < n; ++i) {
    u[i] = path[i].cusp ? 0.0 : largest(limits.speed_mps * limits.speed_mps, [&](double ui) {
      const auto [lo, hi] = feasible_accel(path[i], ui, limits.accel_mps2);
      return lo <= hi;
    });
  }
  u.front() = u.back() = 0.0;
  // Each step i -> i + 1 keeps one acceleration x feasible at point i: u[i + 1] = u[i] + 2 ds x.
  // Backwards from the end at rest: the most u[i] from which some feasible x reaches u[i + 1] or less.
  for (std::size_t i = n - 1; i > 0; --i) {
    const std::size_t j = i - 1;
    u[j] = largest(u[j], [&](double uj) {
      const auto [lo, hi] = feasible_accel(path[j], uj, limits.accel_mps2);
      return lo <= hi && uj + 2.0 * ds[j] * lo <= u[i];
    });
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {  // then forwards, accelerating as hard as the limits allow
    const double most = feasible_accel(path[i], u[i], limits.accel_mps2)[1];
    u[i + 1] = std::min(u[i + 1], std::max(0.0, u[i] + 2.0 * ds[i] * most));
  }
  out.speed_mps.resize(n);
  for (std::size_t i = 0; i < n; ++i) out.speed_mps[i] = std::sqrt(std::max(0.0, u[i]));
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double v = out.speed_mps[i] + out.speed_mps[i + 1];
    if (v > 0.0) out.duration_s += 2.0 * ds[i] / v;
  }
  return out;
}

}  // namespace flatnav
