// Benchmarks of the maps module (issue: maps). Targets: load + EDT of the
// 2000 x 2000 Nav2 benchmark map <= 100 ms; full-map Dijkstra <= 150 ms;
// continuous check of a 10 s trajectory <= 20 us (medians). Issue #33: a laser scan of 720 beams
// integrated, with the clearance field updated, <= 2 ms. Issue #36: the footprint grid and its
// coarse version of the same map, the part of `flatnav plan`'s set-up after the EDT.
//   build/bench/bench_maps --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <filesystem>

#include "flatnav/io/map_readers.hpp"
#include "flatnav/maps/collision.hpp"
#include "flatnav/maps/distance_field.hpp"
#include "flatnav/maps/footprint_grid.hpp"
#include "flatnav/maps/obstacle_layer.hpp"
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

void BM_FootprintGrid2000(benchmark::State& state) {
  if (!std::filesystem::exists(kBenchmarkMap)) return state.SkipWithError("tests/data/maps missing");
  const ClearanceField field(read_map_server(kBenchmarkMap));
  const double radius_m = Robot().footprint_radius_m();
  constexpr int kCoarseBlock = 6;  // the lattice planner's 0.3 m blocks on this 5 cm map
  for (auto _ : state) {
    const FootprintGrid grid(field, radius_m);
    benchmark::DoNotOptimize(grid.coarsened(kCoarseBlock).width());
  }
}
BENCHMARK(BM_FootprintGrid2000)->Unit(benchmark::kMillisecond);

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

/// A 720-beam scan (360 degrees, 10 m) from a sensor driving along +x at 1 m/s and 10 Hz, its scans
/// integrated into an obstacle layer over the map and the clearance field updated from the cells they
/// changed. A 0.3 m disc the map lacks stands 1.5 m ahead of the first pose. `flicker`: it is there
/// on every other scan only, so that each scan marks or clears it (an obstacle that appears or goes,
/// the layer's costliest case); otherwise it stays, and scans only refine its rim.
void laser_scans(benchmark::State& state, const std::string& map_yaml, std::array<double, 2> start_m, bool flicker) {
  const OccupancyGrid grid = read_map_server(map_yaml);
  ObstacleLayer layer(grid);
  ClearanceField field(grid);
  const ScanGeometry scan{-M_PI, 2.0 * M_PI / 720, 0.05, 10.0};
  const std::vector<Disc> disc{{{start_m[0] + 1.5, start_m[1]}, 0.3}};
  std::vector<std::vector<float>> scans;  // simulated beforehand: the benchmark times integration only
  for (int k = 0; k < 64; ++k)
    scans.push_back(simulate_scan(grid, flicker && k % 2 ? std::vector<Disc>{} : disc,
                                  {start_m[0] + 0.1 * (k % 8), start_m[1]}, 0.0, scan, 720));
  long k = 0, rows = 0, changed = 0;
  for (auto _ : state) {
    const std::vector<float>& ranges = scans[std::size_t(k % 64)];
    layer.integrate({start_m[0] + 0.1 * (k % 8), start_m[1]}, 0.0, scan, ranges.data(), ranges.size());
    const std::vector<CellIndex> changes = layer.take_changes();
    changed += long(changes.size());
    rows += field.update(layer.grid(), changes);
    ++k;
  }
  state.counters["cells_changed"] = benchmark::Counter(double(changed), benchmark::Counter::kAvgIterations);
  state.counters["rows_recomputed"] = benchmark::Counter(double(rows), benchmark::Counter::kAvgIterations);
  state.counters["marked"] = double(layer.marked_cells());
}

const std::string kDepot = FLATNAV_SOURCE_DIR "/config/maps/depot.yaml";
void BM_LaserScan720_Depot(benchmark::State& state) { laser_scans(state, kDepot, {2.5, 2.0}, false); }
void BM_LaserScan720_DepotObstacleComesAndGoes(benchmark::State& state) {
  laser_scans(state, kDepot, {2.5, 2.0}, true);
}
void BM_LaserScan720_100by100_15ObstacleComesAndGoes(benchmark::State& state) {
  if (!std::filesystem::exists(kBenchmarkMap)) return state.SkipWithError("tests/data/maps missing");
  laser_scans(state, kBenchmarkMap, {50.0, 50.0}, true);
}
BENCHMARK(BM_LaserScan720_Depot)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LaserScan720_DepotObstacleComesAndGoes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LaserScan720_100by100_15ObstacleComesAndGoes)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace flatnav

BENCHMARK_MAIN();
