// Re-planning from a pushed state (issue: closed loop): the response the loop
// computes the control step it notices a push — rejoin the plan with one
// regenerated segment, else a map-checked stopping trajectory — must fit in
// one 2 ms control step. 64 pushed states along a plan on the bundled depot
// map: the plan's state at 64 instants with 0.3 m/s added in 64 directions and
// 5 cm of drift (lean acceleration unmeasured). The loop now notices a push before
// it drifts; the drift keeps these states comparable with earlier figures.
//   build/bench/bench_closed_loop --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>

#include "flatnav/nav/random_trips.hpp"
#include "flatnav/io/map_readers.hpp"
#include "flatnav/io/primitive_library_yaml.hpp"
#include "flatnav/planner/replan.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav {
namespace {

struct PushedStates {
  const Robot robot;
  NavigationWorld world;
  Chain plan;
  std::vector<std::pair<double, PlanarState>> states;

  PushedStates()
      : world(robot, read_map_server(FLATNAV_SOURCE_DIR "/config/maps/depot.yaml"),
              generate_library(robot.flat(), default_lattice(robot.model()))) {
    plan = plan_on_lattice(world.constants(), world.planning_map(), world.library(), at_rest({2.5, 2}),
                           std::array<double, 2>{25.0, 7.3})
               .chain;
    const auto samples = sample_trajectory(world.constants(), plan, 0.002);
    for (int i = 0; i < 64; ++i) {
      const TrajectorySample& s = samples[(samples.size() - 1) * (i + 1) / 66];
      const double heading = 2.0 * M_PI * i / 64.0;
      PlanarState m{s.x, s.y};
      m.x.v_mps += 0.3 * std::cos(heading), m.y.v_mps += 0.3 * std::sin(heading);
      m.x.x_m += 0.05 * std::cos(heading), m.y.x_m += 0.05 * std::sin(heading);
      m.x.lean_accel_radps2 = m.y.lean_accel_radps2 = 0.0;
      states.push_back({s.t_s, m});
    }
  }
};

void BM_ResponseToAPush(benchmark::State& state) {
  static const PushedStates pushed;
  std::size_t i = 0;
  long rejoined = 0, calls = 0;
  for (auto _ : state) {
    const auto& [t, m] = pushed.states[i++ % pushed.states.size()];
    const Response r = respond_to_disturbance(pushed.world, pushed.plan, t, m);
    benchmark::DoNotOptimize(r.plan.segments.data());
    rejoined += r.replan.kind == ReplanKind::kRejoin && r.replan.status == PlanStatus::kOk;
    ++calls;
  }
  state.counters["rejoined_fraction"] = double(rejoined) / double(calls);
}
BENCHMARK(BM_ResponseToAPush)->Unit(benchmark::kMicrosecond)->Iterations(640);

/// The slowest response: moving at 0.5 m/s straight at a long wall, 2 to 30 cm from touching it, so
/// that no one-segment stop clears it (straight, or swerving) with the tracking margin or without,
/// and the braking stops are searched on both passes; the nearest few distances find none at all.
void BM_MapCheckedStopAtAWall(benchmark::State& state) {
  const Robot robot;
  OccupancyGrid grid;
  grid.width = 240, grid.height = 160, grid.resolution_m = 0.05;
  grid.cells.assign(std::size_t(grid.width) * grid.height, Cell::kFree);
  for (int iy = 0; iy < 100; ++iy) {
    for (int ix = 118; ix < 122; ++ix) grid.at(ix, iy) = Cell::kOccupied;  // x = 5.9 to 6.1 m
  }
  const ClearanceField field(grid);
  const double bare = robot.footprint_radius_m(), emergency = robot.limits().emergency_plan_lean_rad();
  const PlanningMap map(field, bare + 0.1);
  std::vector<PlanarState> states;
  for (int cm = 2; cm <= 30; cm += 2) states.push_back({{5.9 - bare - 0.01 * cm, 0.5, 0.0, 0.0, 0.0}, {2.5, 0.0, 0.0, 0.0, 0.0}});
  std::size_t i = 0;
  long braking = 0, calls = 0;
  for (auto _ : state) {
    const CheckedStop stop = map_checked_stop(robot.flat(), map, states[i++ % states.size()], robot.limits().normal.lean_limit_rad,
                                              emergency, bare);
    benchmark::DoNotOptimize(stop.chain.segments.data());
    braking += stop.chain.segments.size() == 2;
    ++calls;
  }
  state.counters["braking_fraction"] = double(braking) / double(calls);
}
BENCHMARK(BM_MapCheckedStopAtAWall)->Unit(benchmark::kMicrosecond)->Iterations(150);

}  // namespace
}  // namespace flatnav

BENCHMARK_MAIN();
