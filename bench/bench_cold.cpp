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
// BM_PlanCommand/<map>[_Cached]: `flatnav plan` as a whole process on seeded pairs (median_ms, p90_ms,
// max_ms of the wall time from spawn to exit; no_path: answers of exit 1), without and with the map's
// cache. FLATNAV_BENCH_COMMAND_PAIRS (default 20), FLATNAV_BENCH_SEED (42).
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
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

/// Runs `argv` (the program first) with its output discarded; the wall time from spawn to exit, ms,
/// and its exit code (-1 when it could not run or did not exit).
std::pair<double, int> run_command_ms(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const auto begin = Clock::now();
  const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return {0.0, -1};
  int status = 0;
  waitpid(pid, &status, 0);
  return {us_since(begin) / 1000.0, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}

/// Seeded start and goal pairs more than 3 m apart where the footprint grown by the default margin
/// and a little fits (the planner decides whether they are joined).
std::vector<std::array<std::array<double, 2>, 2>> command_pairs(const OccupancyGrid& grid, int count, unsigned seed) {
  const Robot robot;
  const ClearanceField field(grid);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> ux(0, grid.width - 1), uy(0, grid.height - 1);
  const auto draw = [&] {
    for (;;) {
      const double x = grid.center_x_m(ux(rng)), y = grid.center_y_m(uy(rng));
      if (field.footprint_free(x, y, robot.footprint_radius_m() + 0.1)) return std::array<double, 2>{x, y};
    }
  };
  std::vector<std::array<std::array<double, 2>, 2>> pairs;
  while (static_cast<int>(pairs.size()) < count) {
    const auto a = draw(), b = draw();
    if (std::hypot(a[0] - b[0], a[1] - b[1]) > 3.0) pairs.push_back({a, b});
  }
  return pairs;
}

/// `flatnav plan` as a whole process (map load, set-up, plan, CSV) on seeded pairs of a map, from a
/// copy of the map in a scratch folder: without a cache, or with `flatnav map --cache` run first.
void BM_PlanCommand(benchmark::State& state, const std::string& map, bool cached) {
  const int count = std::max(1, bench::env_int("FLATNAV_BENCH_COMMAND_PAIRS", 20));
  char folder[] = "/tmp/flatnav-bench-XXXXXX";
  if (mkdtemp(folder) == nullptr) return state.SkipWithError("no scratch folder");
  const std::filesystem::path source = std::filesystem::path(FLATNAV_SOURCE_DIR) / map;
  for (const std::string& file : map_files(source.string()))
    std::filesystem::copy_file(file, std::filesystem::path(folder) / std::filesystem::path(file).filename());
  const std::string copy = (std::filesystem::path(folder) / source.filename()).string();
  const std::string cli = FLATNAV_CLI_PATH, out = std::string(folder) + "/plan.csv";
  if (cached && run_command_ms({cli, "map", "--map", copy, "--cache"}).second != 0)
    return state.SkipWithError("flatnav map --cache failed");
  const auto pairs = command_pairs(read_map_server(copy), count, unsigned(bench::env_int("FLATNAV_BENCH_SEED", 42)));
  for (auto _ : state) {
    std::vector<double> ms;
    int no_path = 0;
    for (const auto& [a, b] : pairs) {
      char start[64], goal[64];
      std::snprintf(start, sizeof start, "%.3f,%.3f", a[0], a[1]);
      std::snprintf(goal, sizeof goal, "%.3f,%.3f", b[0], b[1]);
      const auto [wall_ms, code] =
          run_command_ms({cli, "plan", "--map", copy, "--start", start, "--goal", goal, "--out", out});
      if (code != 0 && code != 1) return state.SkipWithError("flatnav plan failed");
      ms.push_back(wall_ms), no_path += code == 1;
    }
    state.counters["median_ms"] = percentile(ms, 0.5);
    state.counters["p90_ms"] = percentile(ms, 0.9);
    state.counters["max_ms"] = percentile(ms, 1.0);
    state.counters["pairs"] = static_cast<double>(pairs.size());
    state.counters["no_path"] = no_path;
  }
  std::filesystem::remove_all(folder);
}

BENCHMARK_CAPTURE(BM_PlanCommand, 100by100_15, "tests/data/maps/100by100_15.yaml", false)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlanCommand, 100by100_15_Cached, "tests/data/maps/100by100_15.yaml", true)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlanCommand, warehouse, "tests/data/maps/warehouse.yaml", false)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlanCommand, warehouse_Cached, "tests/data/maps/warehouse.yaml", true)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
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
