#include "flatnav/primitives/lattice.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <thread>
#include <tuple>

#include "flatnav/primitives/keyframe.hpp"
#include "flatnav/primitives/planar_extrema.hpp"
#include "scale_search.hpp"

namespace flatnav {
namespace {

constexpr double kSpeedTolerance = 1e-6;  // relative: cruising exactly at a speed is within it
constexpr double kLongest_s = 100.0;
constexpr double kDetourFactor = 2.5;

PlanarProblem lattice_problem(const PlanarState& from_state, const std::array<double, 2>& to_p,
                              const std::array<double, 2>& to_v) {
  const Keyframe from = keyframe_at_state(0.0, from_state);
  const Keyframe to =
      keyframe_at_state(1.0, PlanarState{{to_p[0], to_v[0], 0.0, 0.0, 0.0}, {to_p[1], to_v[1], 0.0, 0.0, 0.0}});
  return planar_problem(from, to);
}

struct Trial {
  SolveStatus status;
  PlanarSegment segment;
  double ratio;  // worst of lean / limit and speed / limit
};

Trial try_duration(const FlatConstants& k, const PlanarProblem& problem, double duration_s, double lean_limit,
                   double speed_limit) {
  const PlanarSolution s = solve_planar(k, problem, duration_s);
  if (s.status != SolveStatus::kOk) return {s.status, {}, 0.0};
  const double lean = max_combined_lean_rad(s.segment, k.gravity_mps2) / lean_limit;
  const double speed = max_speed_mps(s.segment, k) / (speed_limit * (1 + kSpeedTolerance));
  return {SolveStatus::kOk, s.segment, std::max(lean, speed)};
}

}  // namespace

Validation LatticeConfig::validate() const { return Validation::from_problem(first_problem()); }

std::string LatticeConfig::first_problem() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(resolution_m)) return "resolution_m must be positive";
  if (speeds_mps.empty() || speeds_mps.front() != 0.0) return "speeds_mps must start with 0";
  for (std::size_t i = 1; i < speeds_mps.size(); ++i) {
    if (!(speeds_mps[i] > speeds_mps[i - 1]) || !std::isfinite(speeds_mps[i])) {
      return "speeds_mps must increase strictly";
    }
  }
  if (!positive(speed_limit_mps) || speeds_mps.back() > speed_limit_mps)
    return "speeds_mps must not exceed the speed limit";
  if (directions < 1 || directions > 64) return "directions must be 1..64";
  if (durations_s.empty()) return "durations_s must not be empty";
  for (double d : durations_s) {
    if (!positive(d)) return "durations_s must be positive";
  }
  for (double d : rest_steps_m) {
    if (!positive(d)) return "rest_steps_m must be positive";
  }
  if (!positive(lean_limit_rad) || lean_limit_rad >= M_PI / 4)
    return "the lean limit must be positive and below 45 degrees";
  return {};
}

std::vector<std::array<double, 2>> lattice_velocities(const LatticeConfig& config) {
  std::vector<std::array<double, 2>> velocities{{0.0, 0.0}};
  for (std::size_t s = 1; s < config.speeds_mps.size(); ++s) {
    for (int d = 0; d < config.directions; ++d) {
      const double angle = 2.0 * M_PI * d / config.directions;
      velocities.push_back({config.speeds_mps[s] * std::cos(angle), config.speeds_mps[s] * std::sin(angle)});
    }
  }
  return velocities;
}

Regenerated regenerate_primitive(const FlatConstants& k, const PlanarState& from,
                                 const std::array<double, 2>& to_position_m,
                                 const std::array<double, 2>& to_velocity_mps, double lean_limit_rad,
                                 double speed_limit_mps, double duration_s) {
  const PlanarProblem problem = lattice_problem(from, to_position_m, to_velocity_mps);
  const Trial first = try_duration(k, problem, duration_s, lean_limit_rad, speed_limit_mps);
  if (first.status != SolveStatus::kOk || first.ratio <= 1.0) return {first.status, first.segment};
  Trial best = first;
  auto trial = [&](double scale) {
    const Trial t = try_duration(k, problem, duration_s * scale, lean_limit_rad, speed_limit_mps);
    if (t.status == SolveStatus::kOk && t.ratio <= 1.0 &&
        (best.ratio > 1.0 || t.segment.duration_s() < best.segment.duration_s())) {
      best = t;
    }
    return ScaleTrial{t.status, t.ratio};
  };
  const ScaleSearch search = find_shortest_scale(trial, first.ratio, 1.005, kLongest_s / duration_s);
  if (search.status != SolveStatus::kOk) return {search.status, {}};
  return {SolveStatus::kOk, best.segment};
}

Regenerated shortest_primitive(const FlatConstants& k, const PlanarState& from,
                               const std::array<double, 2>& to_position_m, const std::array<double, 2>& to_velocity_mps,
                               double lean_limit_rad, double speed_limit_mps, double guess_s) {
  const PlanarProblem problem = lattice_problem(from, to_position_m, to_velocity_mps);
  auto attempt = [&](double t) { return try_duration(k, problem, t, lean_limit_rad, speed_limit_mps); };
  // Bracket [lo infeasible, hi feasible] around the guess, then bisect geometrically to 1%.
  double lo = guess_s, hi = guess_s;
  Trial at_hi = attempt(hi);
  if (at_hi.status != SolveStatus::kOk) return {at_hi.status, {}};
  if (at_hi.ratio <= 1.0) {
    for (lo = hi / 1.5;; lo /= 1.5) {
      if (lo < 0.05) return {SolveStatus::kOk, at_hi.segment};
      const Trial t = attempt(lo);
      if (t.status != SolveStatus::kOk || t.ratio > 1.0) break;
      hi = lo, at_hi = t;
    }
  } else {
    while (at_hi.ratio > 1.0) {
      lo = hi;
      hi *= 1.5;
      if (hi > kLongest_s) return {SolveStatus::kLeanLimitUnreachable, {}};
      at_hi = attempt(hi);
      if (at_hi.status != SolveStatus::kOk) return {at_hi.status, {}};
    }
  }
  while (hi / lo > 1.01) {
    const double mid = std::sqrt(lo * hi);
    const Trial t = attempt(mid);
    if (t.status == SolveStatus::kOk && t.ratio <= 1.0) {
      hi = mid, at_hi = t;
    } else {
      lo = mid;
    }
  }
  return {SolveStatus::kOk, at_hi.segment};
}

namespace {

struct Candidate {
  int start;  // velocity indices
  int end;
  std::array<long, 2> cells;
  double nominal_s;
};

/// Neighbouring velocities of a lattice velocity: the same, one speed step either way, one direction
/// either way (and their combinations), stopping, and from rest every first-speed velocity.
std::vector<int> neighbours(const LatticeConfig& c, int index) {
  const int n = c.directions, speeds = static_cast<int>(c.speeds_mps.size());
  std::vector<int> out{0};
  auto at = [&](int speed, int dir) { return speed == 0 ? 0 : 1 + (speed - 1) * n + ((dir % n) + n) % n; };
  if (index == 0) {
    for (int d = 0; d < n && speeds > 1; ++d) out.push_back(at(1, d));
    return out;
  }
  const int speed = 1 + (index - 1) / n, dir = (index - 1) % n;
  for (int ds = -1; ds <= 1; ++ds) {
    const int s = speed + ds;
    if (s < 1 || s >= speeds) continue;
    for (int dd = -1; dd <= 1; ++dd) out.push_back(at(s, dir + dd));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<Candidate> candidates(const LatticeConfig& c, const std::vector<std::array<double, 2>>& v) {
  std::vector<Candidate> out;
  for (int start = 0; start < static_cast<int>(v.size()); ++start) {
    for (int end : neighbours(c, start)) {
      if (start == 0 && end == 0) {
        for (double step : c.rest_steps_m) {
          for (int d = 0; d < c.directions; ++d) {
            const double angle = 2.0 * M_PI * d / c.directions;
            out.push_back({0,
                           0,
                           {std::lround(step * std::cos(angle) / c.resolution_m),
                            std::lround(step * std::sin(angle) / c.resolution_m)},
                           1.0});
          }
        }
        continue;
      }
      for (double t : c.durations_s) {
        // Travel at the mean of the two velocities, rounded onto the grid.
        const std::array<long, 2> cells{std::lround(0.5 * (v[start][0] + v[end][0]) * t / c.resolution_m),
                                        std::lround(0.5 * (v[start][1] + v[end][1]) * t / c.resolution_m)};
        if (cells[0] != 0 || cells[1] != 0) out.push_back({start, end, cells, t});
      }
    }
  }
  return out;
}

}  // namespace

LatticeConfig default_lattice(const RobotModel& robot) {
  LatticeConfig c;
  c.lean_limit_rad = robot.lean_limit_rad;
  c.speed_limit_mps = robot.speed_limit_mps;
  for (double& s : c.speeds_mps) s *= robot.speed_limit_mps;  // the defaults are fractions of a 1 m/s limit
  return c;
}

PrimitiveLibrary generate_library(const FlatConstants& k, const LatticeConfig& config, GenerationReport* report,
                                  int threads, const GenerationProgress& progress) {
  PrimitiveLibrary library{config, {}};
  const auto velocities = lattice_velocities(config);
  std::vector<Candidate> todo = candidates(config, velocities);
  // Keep one primitive per (start, end, displacement): duplicates from different nominal durations.
  {
    std::map<std::tuple<int, int, long, long>, Candidate> unique;
    for (const Candidate& c : todo) unique.emplace(std::tuple{c.start, c.end, c.cells[0], c.cells[1]}, c);
    if (report) report->pruned = static_cast<int>(todo.size() - unique.size());
    todo.clear();
    for (const auto& [key, c] : unique) {
      if (c.cells[0] != 0 || c.cells[1] != 0 || c.start != c.end || c.start != 0) todo.push_back(c);
    }
  }
  if (report) report->candidates = static_cast<int>(todo.size());
  std::vector<Regenerated> solved(todo.size());
  const int workers = threads > 0 ? threads : std::max(1u, std::thread::hardware_concurrency());
  const auto begin = std::chrono::steady_clock::now();
  auto work = [&](int worker) {
    for (std::size_t i = worker; i < todo.size(); i += workers) {
      const Candidate& c = todo[i];
      const AxisState x0{0.0, velocities[c.start][0], 0.0, 0.0, 0.0}, y0{0.0, velocities[c.start][1], 0.0, 0.0, 0.0};
      const std::array<double, 2> to{c.cells[0] * config.resolution_m, c.cells[1] * config.resolution_m};
      const double mean_speed = 0.5 * (std::hypot(velocities[c.start][0], velocities[c.start][1]) +
                                       std::hypot(velocities[c.end][0], velocities[c.end][1]));
      if (mean_speed == 0.0) {  // rest to rest: the shortest duration
        solved[i] = shortest_primitive(k, PlanarState{x0, y0}, to, velocities[c.end], config.lean_limit_rad,
                                       config.speed_limit_mps, c.nominal_s);
      } else {
        // Moving: the kinematic duration (distance over mean speed), stretched if the limits need it. The
        // shortest one overall would speed up between lattice velocities, or turn non-monotonic.
        solved[i] = regenerate_primitive(k, PlanarState{x0, y0}, to, velocities[c.end], config.lean_limit_rad,
                                         config.speed_limit_mps, std::hypot(to[0], to[1]) / mean_speed);
      }
      if (progress && worker == 0 && i % 200 == 0 &&
          std::chrono::steady_clock::now() - begin > std::chrono::seconds(1)) {
        progress(i, todo.size());
      }
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work, w);
  work(0);
  for (std::thread& t : pool) t.join();
  for (std::size_t i = 0; i < todo.size(); ++i) {
    if (solved[i].status != SolveStatus::kOk) {
      if (report) ++report->infeasible;
      continue;
    }
    // Much longer than its nominal duration means a detour (a loop to lose time): dominated.
    const bool rest_to_rest = todo[i].start == 0 && todo[i].end == 0;  // their shortest duration is no detour
    if (!rest_to_rest && solved[i].segment.duration_s() > kDetourFactor * todo[i].nominal_s) {
      if (report) ++report->pruned;
      continue;
    }
    Primitive p;
    p.id = static_cast<int>(library.primitives.size());
    p.start_velocity_mps = velocities[todo[i].start];
    p.end_velocity_mps = velocities[todo[i].end];
    p.displacement_m = {todo[i].cells[0] * config.resolution_m, todo[i].cells[1] * config.resolution_m};
    p.segment = solved[i].segment;
    p.duration_s = p.segment.duration_s();
    p.cost = p.duration_s;
    library.primitives.push_back(p);
  }
  return library;
}

}  // namespace flatnav
