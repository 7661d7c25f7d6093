// Planner harness, the way Nav2 benchmarks its planners: seeded random start/goal pairs more than
// 3 m apart on real and generated maps. A pair counts when a 2-D grid search connects it for the
// footprint (8-connected cells whose centre the footprint clears exactly, no corner cutting; a flood
// fill of the harness's own): the planner must then
// succeed. Per map, the counters:
//   success_rate     plans found / connected pairs, at the default options (2 s budget)
//   median_ms, p90_ms, max_ms   planning time, per-map setup untimed (as a robot stack keeps it)
//   smoothed         fraction of plans that are the smoothed keyframe chain
//   grid_source      plans whose keyframes came from the grid path, not the lattice
//   stop_plans       plans that come to rest (< 0.05 m/s) away from start and goal; stops: how often
//   duration_ratio   median plan duration over the straight-line lower bound (speed limit, and
//                    acceleration g tan(lean limit))
//   path_bound_ratio median of the same bound along the shortest footprint path (8-connected cells,
//                    string-pulled by line of sight) over the straight-line bound: what the map's
//                    geometry alone costs, before any planner
//   over_path_bound  median plan duration over the path bound: what the planner costs
//   over_path_length median plan length over the shortest footprint path's: what its route costs
//   over_topp, over_topp_p90   plan duration over the time-optimal timing of its own path (speed
//                    limit, and g tan(lean limit) per axis): what its timing costs
//   margin_kept      share of plans that keep the default 5 cm margin off obstacles (all planning
//                    is with it, as flatnav plan's is); margin_missed: plans that did not although the
//                    harness's flood fill joins start and goal for the grown footprint (should be 0)
//   gap_under_1cm, gap_under_5cm   plans whose footprint passes that close to an obstacle
// *_NoDivision: the same with PlannerOptions::keyframe_spacing_m = 0: no division and no pulled
// waypoints (the ramp keyframes stay): what the division buys.
// BM_Geometric/<map>_<planner>: OMPL's RRT-Connect and BIT* alone on the same pairs, in the plane for
// the footprint: solve() to a first path (median_ms, p90_ms, max_ms, success_rate), side by side.
// BM_BudgetKept/<map>: the lattice planner's wall time against budgets of 1 to 50 ms on every
// bench map; BM_BudgetKept_Ompl: OMPL's keyframe sources against 100 and 500 ms.
// Failed pairs are listed on stderr (every pair with FLATNAV_BENCH_VERBOSE=1). Pairs per map:
// FLATNAV_BENCH_PAIRS (default 50); seed: FLATNAV_BENCH_SEED (default 42); FLATNAV_BENCH_REPEATS (default 1)
// plans the pairs in that many passes and counts each pair's median time (steadier figures on a shared
// machine; a pass plans every pair once, so no query reuses a heuristic searched to its own goal).
//   build/bench/bench_planner
//   build/bench/bench_planner --benchmark_filter=warehouse
#include <benchmark/benchmark.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <queue>
#include <random>

#include "bench_stats.hpp"
#include "flatnav/io/map_readers.hpp"
#include "flatnav/io/primitive_library_yaml.hpp"
#include "flatnav/maps/distance_field.hpp"
#include "flatnav/maps/generated_map.hpp"
#include "flatnav/planner/lattice_planner.hpp"
#include "flatnav/planner/margin.hpp"
#include "flatnav/planner/ompl_keyframes.hpp"
#include "flatnav/planner/ompl_planner.hpp"
#include "flatnav/planner/time_optimal.hpp"
#include "flatnav/primitives/robot.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav {
namespace {

using flatnav::bench::env_int;
using flatnav::bench::percentile;

enum class Source { kLattice, kAnytime, kRrtConnect, kLatticeNoDivision };

OccupancyGrid load(const std::string& name) {
  if (name == "building") return generated_building(1);
  if (name == "building2") return generated_building(2, {.min_door_m = 0.55, .max_door_m = 0.9});
  if (name == "depot") return read_map_server(FLATNAV_SOURCE_DIR "/config/maps/depot.yaml");
  return read_map_server(FLATNAV_SOURCE_DIR "/tests/data/maps/" + name + ".yaml");
}

/// The shortest time any trajectory needs for a straight distance: accelerate at a = g tan(lean
/// limit) to the speed limit, cruise, brake.
double straight_line_lower_bound_s(double distance_m, const Robot& robot) {
  const double a = robot.limits().accel_mps2(), v = robot.limits().normal.speed_limit_mps;
  return distance_m >= v * v / a ? distance_m / v + v / a : 2.0 * std::sqrt(distance_m / a);
}

/// The length of the chain's path (its speed integrated at 20 ms).
double chain_length_m(const FlatConstants& k, const Chain& chain) {
  double length = 0.0;
  const auto samples = sample_trajectory(k, chain, 0.02);
  for (std::size_t i = 1; i < samples.size(); ++i)
    length += std::hypot(samples[i].x.x_m - samples[i - 1].x.x_m, samples[i].y.x_m - samples[i - 1].y.x_m);
  return length;
}

/// Times the plan comes to rest away from its ends (0.3 m from start and goal).
int interior_stops(const FlatConstants& k, const Chain& chain, const std::array<double, 2>& start,
                   const std::array<double, 2>& goal) {
  int stops = 0;
  bool stopped = true;  // at the start
  for (const auto& s : sample_trajectory(k, chain, 0.02)) {
    const bool slow = std::hypot(s.x.v_mps, s.y.v_mps) < 0.05;
    const bool away = std::hypot(s.x.x_m - start[0], s.y.x_m - start[1]) > 0.3 &&
                      std::hypot(s.x.x_m - goal[0], s.y.x_m - goal[1]) > 0.3;
    if (slow && !stopped && away) ++stops;
    stopped = slow;
  }
  return stops;
}

/// 8-connected components (no corner cutting) of the passable cells, by a plain flood fill: the
/// harness's own answer to "does a 2-D grid search connect these two cells?", independent of the
/// planner's grids.
std::vector<int> grid_components(const OccupancyGrid& grid, const std::vector<std::uint8_t>& passable) {
  const int w = grid.width, h = grid.height;
  auto open = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && passable[std::size_t(y) * w + x]; };
  std::vector<int> label(passable.size(), 0), queue;
  int next_label = 0;
  for (int start = 0; start < w * h; ++start) {
    if (!passable[start] || label[start]) continue;
    label[start] = ++next_label;
    queue.assign(1, start);
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const int x = queue[head] % w, y = queue[head] / w;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if ((dx || dy) && open(x + dx, y + dy) && (!dx || !dy || (open(x + dx, y) && open(x, y + dy)))) {
            const int n = (y + dy) * w + x + dx;
            if (!label[n]) label[n] = next_label, queue.push_back(n);
          }
        }
      }
    }
  }
  return label;
}

/// Whether every cell the segment between two cell centres passes through is passable (sampled at a
/// quarter cell, which no 8-connected corner can slip between).
bool line_of_sight(const OccupancyGrid& grid, const std::vector<std::uint8_t>& passable, int from, int to) {
  const double x0 = from % grid.width, y0 = from / grid.width, x1 = to % grid.width, y1 = to / grid.width;
  const int steps = static_cast<int>(4.0 * std::hypot(x1 - x0, y1 - y0)) + 1;
  for (int i = 0; i <= steps; ++i) {
    const double t = double(i) / steps;
    const int ix = static_cast<int>(x0 + t * (x1 - x0) + 0.5), iy = static_cast<int>(y0 + t * (y1 - y0) + 0.5);
    if (!passable[std::size_t(iy) * grid.width + ix]) return false;
  }
  return true;
}

/// Length of the shortest 8-connected path between two passable cells (A* with the octile distance,
/// no corner cutting),
/// string-pulled: from each kept point, the path runs straight for as long as the line stays in view.
/// Infinity when they are not connected.
double shortest_path_length_m(const OccupancyGrid& grid, const std::vector<std::uint8_t>& passable, CellIndex a,
                              CellIndex b) {
  const int w = grid.width, h = grid.height, source = a.iy * w + a.ix, target = b.iy * w + b.ix;
  auto open = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && passable[std::size_t(y) * w + x]; };
  std::vector<double> dist(passable.size(), HUGE_VAL);
  std::vector<int> parent(passable.size(), -1);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  auto octile = [&](int c) {
    const double dx = std::abs(c % w - b.ix), dy = std::abs(c / w - b.iy);
    return std::max(dx, dy) + (M_SQRT2 - 1.0) * std::min(dx, dy);
  };
  dist[source] = 0.0;
  queue.push({octile(source), source});
  while (!queue.empty()) {
    const auto [f, c] = queue.top();
    queue.pop();
    if (c == target) break;
    const double d = dist[c];
    if (f > d + octile(c) + 1e-9) continue;
    const int x = c % w, y = c / w;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if ((!dx && !dy) || !open(x + dx, y + dy) || (dx && dy && !(open(x + dx, y) && open(x, y + dy)))) continue;
        const int n = (y + dy) * w + x + dx;
        const double nd = d + ((dx && dy) ? M_SQRT2 : 1.0);
        if (nd < dist[n]) dist[n] = nd, parent[n] = c, queue.push({nd + octile(n), n});
      }
    }
  }
  if (dist[target] == HUGE_VAL) return HUGE_VAL;
  std::vector<int> path;
  for (int c = target; c != -1; c = parent[c]) path.push_back(c);
  std::reverse(path.begin(), path.end());
  double length_cells = 0.0;
  for (std::size_t i = 0; i + 1 < path.size();) {
    std::size_t j = i + 1;
    while (j + 1 < path.size() && line_of_sight(grid, passable, path[i], path[j + 1])) ++j;
    length_cells += std::hypot(path[j] % w - path[i] % w, path[j] / w - path[i] / w);
    i = j;
  }
  return length_cells * grid.resolution_m;
}

/// Cell centres drawn at random (seeded) among the passable cells.
auto free_cell_sampler(const OccupancyGrid& grid, std::vector<std::uint8_t> passable, unsigned seed) {
  return [&grid, passable = std::move(passable), rng = std::mt19937(seed),
          ux = std::uniform_int_distribution<int>(0, grid.width - 1),
          uy = std::uniform_int_distribution<int>(0, grid.height - 1)]() mutable {
    for (;;) {
      const int ix = ux(rng), iy = uy(rng);
      if (passable[std::size_t(iy) * grid.width + ix])
        return std::array<double, 2>{grid.center_x_m(ix), grid.center_y_m(iy)};
    }
  };
}

/// The harness's pairs: `count` seeded draws of two free cells more than 3 m apart (both drawn
/// again while nearer), of which those the flood fill joins are kept. Every per-map benchmark below
/// plans these same pairs.
std::vector<std::array<std::array<double, 2>, 2>> harness_pairs(const OccupancyGrid& grid,
                                                                const std::vector<std::uint8_t>& passable,
                                                                const std::vector<int>& component, int count,
                                                                unsigned seed) {
  auto random_free = free_cell_sampler(grid, passable, seed);
  std::vector<std::array<std::array<double, 2>, 2>> pairs;
  for (int i = 0; i < count; ++i) {
    std::array<double, 2> a = random_free(), b = random_free();
    while (std::hypot(a[0] - b[0], a[1] - b[1]) < 3.0) a = random_free(), b = random_free();
    const CellIndex ga = grid.cell_of(a[0], a[1]), gb = grid.cell_of(b[0], b[1]);
    if (component[std::size_t(ga.iy) * grid.width + ga.ix] == component[std::size_t(gb.iy) * grid.width + gb.ix])
      pairs.push_back({a, b});
  }
  return pairs;
}

void RunPairs(benchmark::State& state, const std::string& map_name, Source source = Source::kLattice) {
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  const int pairs = env_int("FLATNAV_BENCH_PAIRS", 50);
  const bool verbose = env_int("FLATNAV_BENCH_VERBOSE", 0) != 0;
  const int repeats = std::max(1, env_int("FLATNAV_BENCH_REPEATS", 1));
  const Robot robot;
  const FlatConstants& k = robot.flat();
  const OccupancyGrid grid = load(map_name);
  const ClearanceField field(grid);
  const PrimitiveLibrary library = generate_library(k, default_lattice(robot.model()));
  // Once per map, as a robot stack would: the footprint's planning map and the one grown by the
  // default margin, a lattice planner on each (sharing the library's tables).
  const double radius_m = robot.footprint_radius_m();
  const PlanningMap map(field, radius_m), grown(field, radius_m + kDefaultMargin_m);
  const LibraryTablesPtr tables = build_library_tables(k, library);
  LatticePlanner planner(k, map, library, {}, tables), grown_planner(k, grown, library, {}, tables);
  const auto passable = passable_for_footprint(grid, field, radius_m);
  const std::vector<int> component = grid_components(grid, passable);
  const std::vector<int> roomy_component =
      grid_components(grid, passable_for_footprint(grid, field, radius_m + kDefaultMargin_m));
  const PathTimingLimits topp_limits{robot.limits().normal.speed_limit_mps, robot.limits().accel_mps2()};
  const auto harness =
      harness_pairs(grid, passable, component, pairs, static_cast<unsigned>(env_int("FLATNAV_BENCH_SEED", 42)));
  // The plan of pair i, with the options and budget its source asks for.
  const auto plan_pair = [&](std::size_t i) {
    const auto& [a, b] = harness[i];
    PlannerOptions options;
    PlanningProblem problem = planning_problem(at_rest(a), b);
    if (source == Source::kAnytime) options.anytime = true, problem.termination.time_budget_ms = 300;
    if (source == Source::kLatticeNoDivision) options.keyframe_spacing_m = 0.0;
    PlanningProblem ompl_problem = problem;  // RRT-Connect within the robot's limits, in 1 s
    ompl_problem.limits = robot.limits();
    ompl_problem.termination.time_budget_ms = 1000.0;
    // The default margin, as flatnav plan keeps it: on the grown map where it joins start and goal.
    const auto plan_on = [&](const PlanningMap& on, const PlanningProblem& p) {
      if (source == Source::kRrtConnect) return plan_with_ompl(k, on, p);
      return (&on == &grown ? grown_planner : planner).plan(p, options);
    };
    return plan_keeping_margin(
        k, source == Source::kRrtConnect ? ompl_problem : problem, kDefaultMargin_m, grown,
        [&]() -> const PlanningMap& { return map; }, plan_on);
  };
  for (auto _ : state) {
    // Repeats are passes over all the pairs, so that no query follows one to its own goal (which
    // would reuse that query's heuristic distances): every time is a query's from a cold heuristic.
    std::vector<MarginPlan> answers;
    std::vector<std::vector<double>> repeat_ms(harness.size()), repeat_call_ms(harness.size());
    for (int pass = 0; pass < repeats; ++pass) {
      for (std::size_t i = 0; i < harness.size(); ++i) {
        const auto begin = std::chrono::steady_clock::now();
        MarginPlan answer = plan_pair(i);
        repeat_call_ms[i].push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count());
        repeat_ms[i].push_back(answer.plan.planning_time_ms);
        if (pass == 0) answers.push_back(std::move(answer));
      }
    }
    std::vector<double> times, call_times, ratios, path_ratios, over_path, over_length, over_topp;
    int successes = 0, smoothed = 0, grid_source = 0, stop_plans = 0, stops = 0;
    int margin_kept = 0, margin_missed = 0, gap_under_1cm = 0, gap_under_5cm = 0;
    for (std::size_t i = 0; i < harness.size(); ++i) {
      const auto& [a, b] = harness[i];
      const CellIndex gb = grid.cell_of(b[0], b[1]), ga = grid.cell_of(a[0], a[1]);
      const MarginPlan& answer = answers[i];
      const PlanResult& r = answer.plan;
      // The median of the passes' times counts, so that a stray interrupt on a shared machine does not.
      times.push_back(percentile(repeat_ms[i], 0.5));
      call_times.push_back(percentile(repeat_call_ms[i], 0.5));
      if (r.status != PlanStatus::kOk) {
        std::fprintf(stderr, "FAIL %s %.2f,%.2f -> %.2f,%.2f: %s, %ld expansions, %.0f ms\n", map_name.c_str(), a[0],
                     a[1], b[0], b[1], to_string(r.status), r.expansions, r.planning_time_ms);
        continue;
      }
      ++successes;
      margin_kept += answer.margin.kept;
      const bool roomy = roomy_component[std::size_t(ga.iy) * grid.width + ga.ix] != 0 &&
                         roomy_component[std::size_t(ga.iy) * grid.width + ga.ix] ==
                             roomy_component[std::size_t(gb.iy) * grid.width + gb.ix];
      margin_missed += roomy && !answer.margin.kept;
      gap_under_1cm += answer.margin.tightest_gap_m < 0.01;
      gap_under_5cm += answer.margin.tightest_gap_m < 0.05 - 2e-3;
      const double topp_s = time_optimal_timing(path_of(k, r.chain, 0.01), topp_limits).duration_s;
      over_topp.push_back(r.chain.duration_s() / topp_s);
      smoothed += r.smoothed;
      grid_source += r.source == KeyframeSource::kGrid;
      const int n = interior_stops(k, r.chain, a, b);
      stop_plans += n > 0, stops += n;
      const double straight_bound_s = straight_line_lower_bound_s(std::hypot(a[0] - b[0], a[1] - b[1]), robot);
      const double path_m = shortest_path_length_m(grid, passable, ga, gb);
      const double path_bound_s = straight_line_lower_bound_s(path_m, robot);
      over_length.push_back(chain_length_m(k, r.chain) / path_m);
      ratios.push_back(r.chain.duration_s() / straight_bound_s);
      path_ratios.push_back(path_bound_s / straight_bound_s);
      over_path.push_back(r.chain.duration_s() / path_bound_s);
      if (verbose) {
        std::fprintf(stderr,
                     "pair %zu %s (--start %.4f,%.4f --goal %.4f,%.4f): %.1f ms, %ld expansions, source %s, margin %d, "
                     "smoothed %d, "
                     "%zu keyframes, "
                     "duration/straight bound %.2f, path bound/straight %.2f, %d interior stops\n",
                     i, map_name.c_str(), a[0], a[1], b[0], b[1], r.planning_time_ms, r.expansions, to_string(r.source),
                     int(answer.margin.kept), int(r.smoothed), r.keyframes_m.size(),
                     r.chain.duration_s() / straight_bound_s, path_bound_s / straight_bound_s, n);
      }
    }
    const double connected = static_cast<double>(harness.size());
    state.counters["pairs"] = connected;
    state.counters["success_rate"] = connected > 0 ? successes / connected : 0.0;
    state.counters["median_ms"] = percentile(times, 0.5);
    state.counters["p90_ms"] = percentile(times, 0.9);
    state.counters["max_ms"] = percentile(times, 1.0);
    state.counters["call_median_ms"] = percentile(call_times, 0.5);
    state.counters["call_p90_ms"] = percentile(call_times, 0.9);
    state.counters["smoothed"] = successes ? double(smoothed) / successes : 0.0;
    state.counters["grid_source"] = grid_source;
    state.counters["stop_plans"] = stop_plans;
    state.counters["stops"] = stops;
    state.counters["duration_ratio"] = percentile(ratios, 0.5);
    state.counters["path_bound_ratio"] = percentile(path_ratios, 0.5);
    state.counters["over_path_bound"] = percentile(over_path, 0.5);
    state.counters["over_path_length"] = percentile(over_length, 0.5);
    state.counters["over_topp"] = percentile(over_topp, 0.5);
    state.counters["over_topp_p90"] = percentile(over_topp, 0.9);
    state.counters["margin_kept"] = successes ? double(margin_kept) / successes : 0.0;
    state.counters["margin_missed"] = margin_missed;
    state.counters["gap_under_1cm"] = gap_under_1cm;
    state.counters["gap_under_5cm"] = gap_under_5cm;
  }
}

#define FLATNAV_PLANNER_BENCH(map, ...)                                                             \
  void BM_Plan_##map(benchmark::State& state) { RunPairs(state, #map __VA_OPT__(, ) __VA_ARGS__); } \
  BENCHMARK(BM_Plan_##map)->Iterations(1)->Unit(benchmark::kMillisecond)

FLATNAV_PLANNER_BENCH(100by100_15);
FLATNAV_PLANNER_BENCH(100by100_20);
FLATNAV_PLANNER_BENCH(warehouse);
FLATNAV_PLANNER_BENCH(depot);
FLATNAV_PLANNER_BENCH(tb3_sandbox);
FLATNAV_PLANNER_BENCH(building);
FLATNAV_PLANNER_BENCH(building2);

/// OMPL's geometric planners alone on the same pairs as BM_Plan_<map>, in the plane for the footprint
/// (make_plane_space: exact footprint validity, continuous straight motions): the wall time of
/// solve() to a first path, unsimplified, with 1 s at most; the planner and its problem are set up
/// outside the timing. What flatnav's dynamically feasible plans are compared with.
void BM_Geometric(benchmark::State& state, const std::string& map_name, const std::string& planner_name) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  const Robot robot;
  const OccupancyGrid grid = load(map_name);
  const ClearanceField field(grid);
  const PlanningMap map(field, robot.footprint_radius_m());
  const auto passable = passable_for_footprint(grid, field, robot.footprint_radius_m());
  const auto pairs = harness_pairs(grid, passable, grid_components(grid, passable), env_int("FLATNAV_BENCH_PAIRS", 50),
                                   static_cast<unsigned>(env_int("FLATNAV_BENCH_SEED", 42)));
  const ompl::base::SpaceInformationPtr si = make_plane_space(map);
  for (auto _ : state) {
    std::vector<double> ms;
    int solved = 0;
    for (const auto& [a, b] : pairs) {
      auto pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
      ompl::base::ScopedState<ompl::base::RealVectorStateSpace> start(si->getStateSpace()), goal(si->getStateSpace());
      start[0] = a[0], start[1] = a[1], goal[0] = b[0], goal[1] = b[1];
      pdef->setStartAndGoalStates(start, goal, 1e-6);
      pdef->setOptimizationObjective(std::make_shared<ompl::base::PathLengthOptimizationObjective>(si));
      ompl::base::PlannerPtr planner;
      if (planner_name == "rrtconnect") {
        planner = std::make_shared<ompl::geometric::RRTConnect>(si);
      } else {
        auto bit = std::make_shared<ompl::geometric::BITstar>(si);
        bit->setStopOnSolnImprovement(true);  // the first solution
        planner = bit;
      }
      planner->setProblemDefinition(pdef);
      planner->setup();
      const auto begin = std::chrono::steady_clock::now();
      const ompl::base::PlannerStatus status = planner->solve(ompl::base::plannerOrTerminationCondition(
          ompl::base::timedPlannerTerminationCondition(1.0), ompl::base::exactSolnPlannerTerminationCondition(pdef)));
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count());
      solved += status == ompl::base::PlannerStatus::EXACT_SOLUTION;
    }
    state.counters["pairs"] = static_cast<double>(pairs.size());
    state.counters["success_rate"] = pairs.empty() ? 0.0 : double(solved) / pairs.size();
    state.counters["median_ms"] = percentile(ms, 0.5);
    state.counters["p90_ms"] = percentile(ms, 0.9);
    state.counters["max_ms"] = percentile(ms, 1.0);
  }
}

BENCHMARK_CAPTURE(BM_Geometric, 100by100_15_RrtConnect, "100by100_15", "rrtconnect")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Geometric, 100by100_15_BitStar, "100by100_15", "bitstar")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Geometric, warehouse_RrtConnect, "warehouse", "rrtconnect")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Geometric, warehouse_BitStar, "warehouse", "bitstar")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

/// Connected pairs of free cells at least 3 m apart (seeded): the harness's own flood fill says a
/// 2-D grid search joins them for the footprint.
std::vector<std::array<std::array<double, 2>, 2>> connected_pairs(const OccupancyGrid& grid,
                                                                  const ClearanceField& field,
                                                                  double footprint_radius_m, int count, unsigned seed) {
  const auto passable = passable_for_footprint(grid, field, footprint_radius_m);
  const std::vector<int> component = grid_components(grid, passable);
  auto random_free = free_cell_sampler(grid, passable, seed);
  std::vector<std::array<std::array<double, 2>, 2>> pairs;
  for (int tries = 0; static_cast<int>(pairs.size()) < count && tries < 100 * count; ++tries) {
    const std::array<double, 2> a = random_free(), b = random_free();
    if (std::hypot(a[0] - b[0], a[1] - b[1]) < 3.0) continue;
    const CellIndex ga = grid.cell_of(a[0], a[1]), gb = grid.cell_of(b[0], b[1]);
    if (component[std::size_t(ga.iy) * grid.width + ga.ix] != component[std::size_t(gb.iy) * grid.width + gb.ix])
      continue;
    pairs.push_back({a, b});
  }
  return pairs;
}

/// The lattice planner keeps its budget: for budgets of 1, 2, 5, 10, 20 and 50 ms, the wall time of
/// every call (timed around it, not as the planner reports) on FLATNAV_BENCH_BUDGET_PAIRS connected
/// pairs (default 100), one LatticePlanner per map. The target: p99 of the wall time at most budget + max(10%, 0.5 ms).
/// Counters per budget B: p99_over_B (p99 wall time over that allowance: <= 1 meets it), max_ms_B, and plans_B (the
/// share of pairs that got a plan within B).
void BM_BudgetKept(benchmark::State& state, const std::string& map_name) {
  const Robot robot;
  const FlatConstants& k = robot.flat();
  const OccupancyGrid grid = load(map_name);
  const ClearanceField field(grid);
  const PrimitiveLibrary library = generate_library(k, default_lattice(robot.model()));
  const PlanningMap map(field, robot.footprint_radius_m());
  LatticePlanner planner(k, map, library);  // once per map, as a robot stack keeps it
  const bool verbose = env_int("FLATNAV_BENCH_VERBOSE", 0) != 0;
  const auto pairs =
      connected_pairs(grid, field, robot.footprint_radius_m(), env_int("FLATNAV_BENCH_BUDGET_PAIRS", 100),
                      static_cast<unsigned>(env_int("FLATNAV_BENCH_SEED", 42)));
  for (auto _ : state) {
    for (double budget : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0}) {
      std::vector<double> wall_ms;
      int plans = 0;
      for (const auto& [a, b] : pairs) {
        PlanningProblem problem = planning_problem(at_rest(a), b);
        problem.termination.time_budget_ms = budget;
        const auto begin = std::chrono::steady_clock::now();
        const PlanResult r = planner.plan(problem);
        wall_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count());
        plans += r.status == PlanStatus::kOk;
        if (verbose && wall_ms.back() > budget + std::max(0.1 * budget, 0.5)) {
          std::fprintf(
              stderr, "over: %s %.0f ms budget, %.2f ms (--start %.3f,%.3f --goal %.3f,%.3f): %s, %s, %ld expansions\n",
              map_name.c_str(), budget, wall_ms.back(), a[0], a[1], b[0], b[1], to_string(r.status),
              to_string(r.source), r.expansions);
        }
      }
      const std::string b = std::to_string(static_cast<int>(budget));
      const double allowance_ms = budget + std::max(0.1 * budget, 0.5);
      state.counters["p99_over_" + b] = percentile(wall_ms, 0.99) / allowance_ms;
      state.counters["max_ms_" + b] = percentile(wall_ms, 1.0);
      state.counters["plans_" + b] = pairs.empty() ? 0.0 : double(plans) / pairs.size();
    }
    state.counters["pairs"] = static_cast<double>(pairs.size());
  }
}

BENCHMARK_CAPTURE(BM_BudgetKept, 100by100_15, "100by100_15")->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BudgetKept, 100by100_20, "100by100_20")->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BudgetKept, warehouse, "warehouse")->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BudgetKept, depot, "depot")->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BudgetKept, tb3_sandbox, "tb3_sandbox")->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BudgetKept, building, "building")->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BudgetKept, building2, "building2")->Iterations(1)->Unit(benchmark::kMillisecond);

/// Every OMPL keyframe source keeps its budget too: the largest planning time over the budget (+10%
/// allowed), on the building with the narrowest doors, for budgets of 100 ms and 500 ms.
void BM_BudgetKept_Ompl(benchmark::State& state) {
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  const Robot robot;
  const FlatConstants& k = robot.flat();
  const OccupancyGrid grid = load("building2");
  const ClearanceField field(grid);
  const PlanningMap map(field, robot.footprint_radius_m());
  auto random_free = free_cell_sampler(grid, passable_for_footprint(grid, field, robot.footprint_radius_m()), 7);
  for (auto _ : state) {
    double worst = 0.0;
    for (int i = 0; i < 10; ++i) {
      const std::array<double, 2> a = random_free(), b = random_free();
      for (double budget : {100.0, 500.0}) {
        for (OmplKeyframeSource source : {OmplKeyframeSource::kRrtConnect, OmplKeyframeSource::kBitStar}) {
          OmplPlanOptions ompl;
          ompl.source = source;
          PlanningProblem problem = planning_problem(at_rest(a), b);
          problem.limits = robot.limits();
          problem.termination.time_budget_ms = budget;
          const PlanResult r = plan_with_ompl(k, map, problem, ompl);
          if (r.planning_time_ms > 1.1 * budget) {
            std::fprintf(stderr, "over budget: %s, %.0f ms budget, %.2f of it\n",
                         source == OmplKeyframeSource::kRrtConnect ? "RRT-Connect" : "BIT*", budget,
                         r.planning_time_ms / budget);
          }
          worst = std::max(worst, r.planning_time_ms / budget);
        }
      }
    }
    state.counters["worst_time_over_budget"] = worst;
  }
}
BENCHMARK(BM_BudgetKept_Ompl)->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_Plan_100by100_15_Anytime300ms(benchmark::State& state) { RunPairs(state, "100by100_15", Source::kAnytime); }
BENCHMARK(BM_Plan_100by100_15_Anytime300ms)->Iterations(1)->Unit(benchmark::kMillisecond);
void BM_Plan_100by100_15_NoDivision(benchmark::State& state) {
  RunPairs(state, "100by100_15", Source::kLatticeNoDivision);
}
BENCHMARK(BM_Plan_100by100_15_NoDivision)->Iterations(1)->Unit(benchmark::kMillisecond);
void BM_Plan_warehouse_NoDivision(benchmark::State& state) { RunPairs(state, "warehouse", Source::kLatticeNoDivision); }
BENCHMARK(BM_Plan_warehouse_NoDivision)->Iterations(1)->Unit(benchmark::kMillisecond);
void BM_Plan_100by100_15_OmplRrtConnect(benchmark::State& state) {
  RunPairs(state, "100by100_15", Source::kRrtConnect);
}
BENCHMARK(BM_Plan_100by100_15_OmplRrtConnect)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace flatnav

BENCHMARK_MAIN();
