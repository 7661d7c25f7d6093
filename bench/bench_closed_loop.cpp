// Re-planning from a pushed state (issue: closed loop): the response the loop
// computes the control step it notices a push — rejoin the plan with one
// regenerated segment, else a map-checked stopping trajectory — must fit in
// one 2 ms control step. 64 pushed states along a plan on the bundled depot
// map: the plan's state at 64 instants with 0.3 m/s added in 64 directions and
// 5 cm of drift (lean acceleration unmeasured). The loop now notices a push before
// it drifts; the drift keeps these states comparable with earlier figures.
// BM_PushedTrips/<map>: the control step and the searches from a moving state over pushed trips.
//   build/bench/bench_closed_loop --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <string_view>

#include "bench_stats.hpp"

#include "flatnav/io/map_readers.hpp"
#include "flatnav/io/primitive_library_yaml.hpp"
#include "flatnav/planner/replan.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"
#include "flatnav/trips/random_trips.hpp"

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
    plan = plan_on_lattice(world.constants(), world.planning_map(), world.library(),
                           planning_problem(at_rest({2.5, 2}), {25.0, 7.3}))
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
    rejoined += r.replan.kind == ReplanKind::kRejoin && r.replan.ok();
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
  const double bare = robot.footprint_radius_m();
  const PlanningMap map(field, bare + 0.1);
  std::vector<PlanarState> states;
  for (int cm = 2; cm <= 30; cm += 2)
    states.push_back({{5.9 - bare - 0.01 * cm, 0.5, 0.0, 0.0, 0.0}, {2.5, 0.0, 0.0, 0.0, 0.0}});
  std::size_t i = 0;
  long braking = 0, calls = 0;
  for (auto _ : state) {
    const CheckedStop stop = map_checked_stop(robot.flat(), map, states[i++ % states.size()], robot.limits(), bare);
    benchmark::DoNotOptimize(stop.chain.segments.data());
    braking += stop.chain.segments.size() == 2;
    ++calls;
  }
  state.counters["braking_fraction"] = double(braking) / double(calls);
}
BENCHMARK(BM_MapCheckedStopAtAWall)->Unit(benchmark::kMicrosecond)->Iterations(150);

/// Seeded random trips, every one pushed (once, and again with probability 1/2), through the
/// simulation with the navigator as `flatnav run` drives it: the control step (the navigator's
/// respond, wall time, waits for searches at a hand-over left out) over every step of every trip,
/// and the searches from the moving state (after a push, on the stop: their own wall time on the
/// worker). FLATNAV_BENCH_TRIPS trips per map (default 40), seed FLATNAV_BENCH_SEED (default 42).
/// Counters: step_us_p50, _p99, _p999, _max; moving_search_ms_p50, _p90, _max and moving_searches;
/// brakes (stops started), stops (came to rest: no moving plan), trips, reached.
void BM_PushedTrips(benchmark::State& state, const char* map_file) {
  const int count = std::max(1, bench::env_int("FLATNAV_BENCH_TRIPS", 40));
  const unsigned seed = static_cast<unsigned>(bench::env_int("FLATNAV_BENCH_SEED", 42));
  const Robot robot;
  const NavigationWorld world(robot, read_map_server(std::string(FLATNAV_SOURCE_DIR "/") + map_file),
                              generate_library(robot.flat(), default_lattice(robot.model())));
  CampaignOptions campaign;
  campaign.push_probability = 1.0 - 1e-9;  // pushed once, and again with about the same odds: capped below
  std::vector<TripSpec> specs = random_trips(world, count, seed, campaign);
  for (TripSpec& spec : specs) {
    if (spec.pushes.size() > 2) spec.pushes.resize(2);
  }
  TripOptions options;
  options.navigation.planner = closed_loop_planner_options(robot);
  options.worker = make_planning_worker(world, options.navigation.planner);
  for (auto _ : state) {
    StepTimes steps;
    std::vector<double> moving_ms, stop_ms, rejoin_ms;
    long brakes = 0, stops = 0, reached = 0;
    for (const TripSpec& spec : specs) {
      options.pushes = spec.pushes;
      const TripResult trip = run_trip(world, spec.start_m, spec.goal_m, options);
      steps.merge(trip.control_step);
      reached += trip.reached();
      stops += static_cast<long>(trip.stop_reasons.size());
      for (const Replan& r : trip.replans) {
        brakes += r.kind == ReplanKind::kStop;
        if (r.kind == ReplanKind::kStop) stop_ms.push_back(r.time_ms);
        if (r.kind == ReplanKind::kRejoin) rejoin_ms.push_back(r.time_ms);
        if (r.kind == ReplanKind::kSearch && !r.late && std::string_view(r.reason) == "moving")
          moving_ms.push_back(r.time_ms);
      }
    }
    state.counters["step_us_p50"] = steps.percentile_us(0.5);
    state.counters["step_us_p99"] = steps.percentile_us(0.99);
    state.counters["step_us_p999"] = steps.percentile_us(0.999);
    state.counters["step_us_max"] = steps.max_us();
    state.counters["steps"] = static_cast<double>(steps.count());
    state.counters["moving_searches"] = static_cast<double>(moving_ms.size());
    state.counters["moving_search_ms_p50"] = bench::percentile(moving_ms, 0.5);
    state.counters["moving_search_ms_p90"] = bench::percentile(moving_ms, 0.9);
    state.counters["moving_search_ms_max"] = bench::percentile(moving_ms, 1.0);
    state.counters["brakes"] = static_cast<double>(brakes);
    state.counters["stop_ms_max"] = bench::percentile(stop_ms, 1.0);
    state.counters["rejoin_ms_max"] = bench::percentile(rejoin_ms, 1.0);
    state.counters["rejoins"] = static_cast<double>(rejoin_ms.size());
    state.counters["stops"] = static_cast<double>(stops);
    state.counters["trips"] = static_cast<double>(specs.size());
    state.counters["reached"] = static_cast<double>(reached);
  }
}

BENCHMARK_CAPTURE(BM_PushedTrips, Depot, "config/maps/depot.yaml")->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PushedTrips, Warehouse, "tests/data/maps/warehouse.yaml")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PushedTrips, 100by100_15, "tests/data/maps/100by100_15.yaml")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace flatnav

BENCHMARK_MAIN();
