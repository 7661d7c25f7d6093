// Planner harness (issue: planner), the way Nav2 benchmarks its planners: random
// start/goal pairs in free space more than 3 m apart, fixed seed, on the Nav2
// 100 m x 100 m map. Counters: success rate, median and p90 planning time (ms),
// median plan duration over the lower bound (grid path length / speed limit).
// Failed pairs are listed on stderr. Also: the anytime mode with a 300 ms budget
// and RRT-Connect keyframes, on 100by100_15.
// The per-map setup (clearance field, PlanningMap) is built once and not timed.
//   build/bench/bench_planner --benchmark_min_time=0.01
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <random>

#include "flatnav/maps/distance_field.hpp"
#include "flatnav/maps/io/map_readers.hpp"
#include "flatnav/planner/lattice_planner.hpp"
#include "flatnav/planner/ompl_keyframes.hpp"
#include <ompl/util/Console.h>
#include "flatnav/primitives/io/primitive_library_yaml.hpp"
#include "bench_stats.hpp"

namespace flatnav {
namespace {

using flatnav::bench::percentile;

enum class Source { kLattice, kAnytime, kRrtConnect };

void RunPairs(benchmark::State& state, const std::string& map_name, int pairs, Source source = Source::kLattice) {
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  const std::string path = FLATNAV_SOURCE_DIR "/tests/data/maps/" + map_name;
  if (!std::filesystem::exists(path)) return state.SkipWithError("tests/data/maps missing");
  const RobotModel robot;
  const FlatConstants k = flat_constants(robot);
  const OccupancyGrid grid = read_map_server(path);
  const ClearanceField field(grid);
  const PrimitiveLibrary library = generate_library(k, default_lattice(robot));
  const PlanningMap map(field, robot.footprint_radius_m);  // once per map, as a robot stack would
  const auto passable = passable_for_footprint(grid, field, robot.footprint_radius_m + 0.05);
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> ux(0, grid.width - 1), uy(0, grid.height - 1);
  auto random_free = [&] {
    for (;;) {
      const int ix = ux(rng), iy = uy(rng);
      if (passable[std::size_t(iy) * grid.width + ix]) return std::array<double, 2>{grid.center_x_m(ix), grid.center_y_m(iy)};
    }
  };
  for (auto _ : state) {
    std::vector<double> times, ratios;
    int successes = 0, connected = 0;
    for (int i = 0; i < pairs; ++i) {
      std::array<double, 2> a = random_free(), b = random_free();
      while (std::hypot(a[0] - b[0], a[1] - b[1]) < 3.0) b = random_free();
      const CellIndex gb = grid.cell_of(b[0], b[1]), ga = grid.cell_of(a[0], a[1]);
      const DistanceField d = grid_distance_field(grid, passable, gb);
      const double lower = d.at(ga.ix, ga.iy);
      if (!std::isfinite(lower)) continue;  // not connected: not counted
      ++connected;
      PlannerOptions options;
      options.time_budget_ms = 5000;
      if (source == Source::kAnytime) options.anytime = true, options.time_budget_ms = 300;
      OmplPlanOptions ompl;
      ompl.time_budget_ms = 5000;
      const AxisState sx{a[0], 0, 0, 0, 0}, sy{a[1], 0, 0, 0, 0};
      const PlanResult r = source == Source::kRrtConnect
                               ? plan_with_ompl(k, map, {robot.lean_limit_rad, robot.speed_limit_mps}, sx, sy, {b, {}}, ompl)
                               : plan_on_lattice(k, map, library, sx, sy, b, options);
      times.push_back(r.planning_time_ms);
      if (r.status != PlanStatus::kOk) fprintf(stderr, "FAIL %s %.2f,%.2f -> %.2f,%.2f: %s, %ld exp %.0f ms\n", map_name.c_str(), a[0], a[1], b[0], b[1], to_string(r.status), r.expansions, r.planning_time_ms);
      if (r.status == PlanStatus::kOk) {
        ++successes;
        ratios.push_back(r.chain.duration_s() / (lower / robot.speed_limit_mps));
      }
    }
    state.counters["success_rate"] = connected ? double(successes) / connected : 0.0;
    state.counters["median_ms"] = percentile(times, 0.5);
    state.counters["p90_ms"] = percentile(times, 0.9);
    state.counters["duration_ratio"] = percentile(ratios, 0.5);
    state.counters["pairs"] = connected;
  }
}

void BM_Plan100by100_15(benchmark::State& state) { RunPairs(state, "100by100_15.yaml", 20); }
BENCHMARK(BM_Plan100by100_15)->Iterations(1)->Unit(benchmark::kMillisecond);
void BM_Plan100by100_20(benchmark::State& state) { RunPairs(state, "100by100_20.yaml", 20); }
BENCHMARK(BM_Plan100by100_20)->Iterations(1)->Unit(benchmark::kMillisecond);
void BM_Plan100by100_15_Anytime300ms(benchmark::State& state) { RunPairs(state, "100by100_15.yaml", 20, Source::kAnytime); }
BENCHMARK(BM_Plan100by100_15_Anytime300ms)->Iterations(1)->Unit(benchmark::kMillisecond);
void BM_Plan100by100_15_OmplRrtConnect(benchmark::State& state) { RunPairs(state, "100by100_15.yaml", 20, Source::kRrtConnect); }
BENCHMARK(BM_Plan100by100_15_OmplRrtConnect)->Iterations(1)->Unit(benchmark::kMillisecond);
void BM_PlanWarehouse(benchmark::State& state) { RunPairs(state, "warehouse.yaml", 20); }
BENCHMARK(BM_PlanWarehouse)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace flatnav

BENCHMARK_MAIN();
