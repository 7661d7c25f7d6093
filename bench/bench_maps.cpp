// Benchmarks of the maps module (issue: maps). Targets: load + EDT of the
// 2000 x 2000 Nav2 benchmark map <= 100 ms; full-map Dijkstra <= 150 ms;
// continuous check of a 10 s trajectory <= 20 us (medians).
//   build/bench/bench_maps --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <filesystem>

#include "flatnav/io/map_readers.hpp"
#include "flatnav/maps/collision.hpp"
#include "flatnav/maps/distance_field.hpp"
#include "flatnav/primitives/robot.hpp"

namespace flatnav {
namespace {

const std::string kBenchmarkMap = FLATNAV_SOURCE_DIR "/tests/data/maps/100by100_15.yaml";

void BM_LoadAndEdt2000(benchmark::State& state) {
  if (!std::filesystem::exists(kBenchmarkMap)) return state.SkipWithError("tests/data/maps missing");
  for (auto _ : state) {
    const OccupancyGrid grid = read_map_server(kBenchmarkMap);
    const ClearanceField field(grid);
    benchmark::DoNotOptimize(field.max_clearance_m());
  }
}
BENCHMARK(BM_LoadAndEdt2000)->Unit(benchmark::kMillisecond);

void BM_Edt2000(benchmark::State& state) {
  if (!std::filesystem::exists(kBenchmarkMap)) return state.SkipWithError("tests/data/maps missing");
  const OccupancyGrid grid = read_map_server(kBenchmarkMap);
  for (auto _ : state) benchmark::DoNotOptimize(ClearanceField(grid).max_clearance_m());
}
BENCHMARK(BM_Edt2000)->Unit(benchmark::kMillisecond);

void BM_DijkstraFullMap2000(benchmark::State& state) {
  if (!std::filesystem::exists(kBenchmarkMap)) return state.SkipWithError("tests/data/maps missing");
  const OccupancyGrid grid = read_map_server(kBenchmarkMap);
  const auto passable = passable_cells(grid);
  CellIndex goal{1000, 1000};
  while (!passable[std::size_t(goal.iy) * grid.width + goal.ix]) ++goal.ix;
  for (auto _ : state) benchmark::DoNotOptimize(grid_distance_field(grid, passable, goal).distance_m.data());
}
BENCHMARK(BM_DijkstraFullMap2000)->Unit(benchmark::kMillisecond);

void BM_ContinuousCheck10s(benchmark::State& state) {
  // A 10 s chain through an open room with a wall 1 m beside the path.
  OccupancyGrid grid;
  grid.width = 400;
  grid.height = 200;
  grid.resolution_m = 0.05;
  grid.cells.assign(std::size_t(grid.width) * grid.height, Cell::kFree);
  for (int ix = 0; ix < grid.width; ++ix) grid.at(ix, 60) = Cell::kOccupied;
  const ClearanceField field(grid);
  const FlatConstants k = Robot().flat();
  auto axis = [](double x, bool rest) {
    return rest ? KeyframeAxis{x, 0.0, 0.0, 0.0, 0.0}
                : KeyframeAxis{x, std::nullopt, std::nullopt, std::nullopt, std::nullopt};
  };
  const std::vector<Keyframe> keyframes{{0.0, {axis(2, true), axis(5, true)}},
                                        {3.0, {axis(6, false), axis(5.5, false)}},
                                        {6.0, {axis(10, false), axis(4.5, false)}},
                                        {10.0, {axis(15, true), axis(5, true)}}};
  const Chain chain = solve_chain(k, keyframes).chain;
  long steps = 0;
  for (auto _ : state) {
    const CollisionReport r = check_collision(field, chain, k, 0.25);
    steps = r.steps;
    benchmark::DoNotOptimize(r);
  }
  state.counters["steps"] = steps;
}
BENCHMARK(BM_ContinuousCheck10s)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace flatnav

BENCHMARK_MAIN();
