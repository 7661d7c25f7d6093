// Cold against warm: the first call in a fresh process, after only what its owner builds (the Robot,
// the map, the LatticePlanner), against the same call once the process is warm. Each benchmark runs
// this program again as a child per sample (/proc/self/exe --probe=NAME), so every first call is a
// fresh process's; the child prints its first and warm times and the parent takes medians.
//   build/bench/bench_cold
// Counters: first_us (median first call), warm_us (median warm call), first_over_warm (the ratio of
// the medians), samples. FLATNAV_BENCH_COLD_SAMPLES sets the child processes per benchmark (20).
//   segment   solve_planar, ten conditions per axis (2 m rest to rest in 2 s)
//   stretch   stretch_to_limits on that move in 1 s (flatnav trajectory's one-segment path)
//   plan_*    LatticePlanner::plan on a loaded map: the first query against the same query later,
//             with another goal planned in between (so the heuristic's goal distance is not reused)
#include <benchmark/benchmark.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench_stats.hpp"
#include "flatnav/io/map_readers.hpp"
#include "flatnav/planner/lattice_planner.hpp"
#include "flatnav/primitives/keyframe.hpp"
#include "flatnav/primitives/robot.hpp"
#include "flatnav/primitives/time_scaling.hpp"

extern char** environ;

namespace flatnav {
namespace {

using Clock = std::chrono::steady_clock;
using bench::percentile;

double us_since(Clock::time_point t) { return std::chrono::duration<double, std::micro>(Clock::now() - t).count(); }

PlanarProblem rest_to_rest_2m() {
  Keyframe from, to;
  for (int axis = 0; axis < 2; ++axis) from.axes[axis] = {0.0, 0.0, 0.0, 0.0, 0.0}, to.axes[axis] = from.axes[axis];
  to.axes[0].x_m = 2.0;
  return planar_problem(from, to);
}

/// The median of `warm` calls of f, in us.
template <typename F>
double warm_median_us(int calls, F&& f) {
  std::vector<double> us;
  for (int i = 0; i < calls; ++i) {
    const auto t = Clock::now();
    f();
    us.push_back(us_since(t));
  }
  return percentile(us, 0.5);
}

/// The probes, in the child: each prints "first_us warm_us".
int probe_segment() {
  const Robot robot;  // its owner: constructed before the first solve
  const PlanarProblem problem = rest_to_rest_2m();
  auto t = Clock::now();
  PlanarSolution s = solve_planar(robot.flat(), problem, 2.0);
  const double first = us_since(t);
  const double warm =
      warm_median_us(1000, [&] { benchmark::DoNotOptimize(s = solve_planar(robot.flat(), problem, 2.0)); });
  std::printf("%.4f %.4f\n", first, warm);
  return s.status == SolveStatus::kOk ? 0 : 1;
}

int probe_stretch() {
  const Robot robot;
  const PlanarProblem problem = rest_to_rest_2m();
  const ChainLimits& limits = robot.limits().normal;
  auto t = Clock::now();
  StretchResult s = stretch_to_limits(robot.flat(), problem, 1.0, limits.lean_limit_rad, limits.speed_limit_mps);
  const double first = us_since(t);
  const double warm = warm_median_us(200, [&] {
    benchmark::DoNotOptimize(
        s = stretch_to_limits(robot.flat(), problem, 1.0, limits.lean_limit_rad, limits.speed_limit_mps));
  });
  std::printf("%.4f %.4f\n", first, warm);
  return s.status == SolveStatus::kOk ? 0 : 1;
}

/// Map, start, goal, and another goal for the queries in between.
struct PlanCase {
  const char* map;
  std::array<double, 2> start, goal, other;
};

constexpr PlanCase kPlanCases[] = {
    {"config/maps/depot.yaml", {2.5, 2.0}, {25.0, 7.3}, {12.0, 10.5}},
    {"tests/data/maps/warehouse.yaml", {-12.0, -20.0}, {12.0, 20.0}, {-12.0, 18.0}},
    {"tests/data/maps/100by100_15.yaml", {2.0, 2.0}, {90.0, 90.0}, {85.0, 60.0}},
};

int probe_plan(const PlanCase& c) {
  const Robot robot;
  const OccupancyGrid grid = read_map_server(std::string(FLATNAV_SOURCE_DIR "/") + c.map);
  const ClearanceField field(grid);
  const PlanningMap map(field, robot.footprint_radius_m());
  const PrimitiveLibrary library = generate_library(robot.flat(), default_lattice(robot.model()));
  LatticePlanner planner(robot.flat(), map, library);
  auto t = Clock::now();
  const PlanResult first = planner.plan(planning_problem(at_rest(c.start), c.goal));
  const double first_us = us_since(t);
  std::vector<double> warm;
  for (int i = 0; i < 5; ++i) {
    // A real query to another goal: the heuristic then starts again for this one.
    if (planner.plan(planning_problem(at_rest(c.start), c.other)).status != PlanStatus::kOk) return 1;
    t = Clock::now();
    const PlanResult again = planner.plan(planning_problem(at_rest(c.start), c.goal));
    warm.push_back(us_since(t));
    benchmark::DoNotOptimize(again);
  }
  std::printf("%.4f %.4f\n", first_us, percentile(warm, 0.5));
  return first.status == PlanStatus::kOk ? 0 : 1;
}

/// Runs this program as a child with --probe=name and reads its two numbers.
bool run_child(const std::string& name, double& first_us, double& warm_us) {
  int out[2];
  if (pipe(out) != 0) return false;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, out[0]);
  const std::string arg = "--probe=" + name;
  char* argv[] = {const_cast<char*>("bench_cold"), const_cast<char*>(arg.c_str()), nullptr};
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, "/proc/self/exe", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  close(out[1]);
  if (spawned != 0) {
    close(out[0]);
    return false;
  }
  char buffer[128] = {};
  std::size_t got = 0;
  for (ssize_t n; got + 1 < sizeof buffer && (n = read(out[0], buffer + got, sizeof buffer - 1 - got)) > 0;) got += n;
  close(out[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 && std::sscanf(buffer, "%lf %lf", &first_us, &warm_us) == 2;
}

void BM_Cold(benchmark::State& state, const std::string& probe) {
  const int samples = std::max(1, bench::env_int("FLATNAV_BENCH_COLD_SAMPLES", 20));
  for (auto _ : state) {
    std::vector<double> first, warm;
    for (int i = 0; i < samples; ++i) {
      double f = 0.0, w = 0.0;
      if (!run_child(probe, f, w)) {
        state.SkipWithError(("the child probe " + probe + " failed").c_str());
        return;
      }
      first.push_back(f), warm.push_back(w);
    }
    state.counters["first_us"] = percentile(first, 0.5);
    state.counters["warm_us"] = percentile(warm, 0.5);
    state.counters["first_over_warm"] = percentile(first, 0.5) / percentile(warm, 0.5);
    state.counters["first_us_max"] = percentile(first, 1.0);
    state.counters["samples"] = samples;
  }
}

BENCHMARK_CAPTURE(BM_Cold, Segment, "segment")->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Cold, Stretch, "stretch")->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Cold, Plan_Depot, "plan_0")->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Cold, Plan_Warehouse, "plan_1")->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Cold, Plan_100by100_15, "plan_2")->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace flatnav

int main(int argc, char** argv) {
  if (argc == 2 && std::strncmp(argv[1], "--probe=", 8) == 0) {
    const std::string probe = argv[1] + 8;
    if (probe == "segment") return flatnav::probe_segment();
    if (probe == "stretch") return flatnav::probe_stretch();
    if (probe.rfind("plan_", 0) == 0) {
      const int i = std::atoi(probe.c_str() + 5);
      if (i >= 0 && i < static_cast<int>(std::size(flatnav::kPlanCases)))
        return flatnav::probe_plan(flatnav::kPlanCases[i]);
    }
    std::fprintf(stderr, "bench_cold: unknown probe %s\n", probe.c_str());
    return 2;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
