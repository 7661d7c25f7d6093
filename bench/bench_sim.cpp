// Benchmark of the simulation (issues: simulation, core speed). Target: a 10 s plan with the
// cascaded controller runs at 5,000x real time or more ("x_real_time" counter).
//   build/bench/bench_sim --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "flatnav/primitives/keyframe.hpp"
#include "flatnav/primitives/stopping.hpp"
#include "flatnav/sim/simulator.hpp"

namespace flatnav {
namespace {

void BM_Cascaded10sPlan(benchmark::State& state) {
  const Robot robot;
  const FlatConstants& k = robot.flat();
  const KeyframeAxis rest{0.0, 0.0, 0.0, 0.0, 0.0}, goal_x{3.0, 0.0, 0.0, 0.0, 0.0}, goal_y{1.5, 0.0, 0.0, 0.0, 0.0};
  const PlanarSolution plan = solve_planar(k, planar_problem({0.0, {rest, rest}}, {10.0, {goal_x, goal_y}}), 10.0);
  const Reference reference = Reference::from_chain(Chain{{plan.segment}, 0.0}, k);
  SimulationOptions options;
  options.settle_s = 0.0;      // exactly the 10 s plan
  options.record_log = false;  // the physics and the controller, not the memory of the log
  for (auto _ : state) benchmark::DoNotOptimize(simulate(robot, reference, options).final_error_m);
  state.counters["x_real_time"] = benchmark::Counter(10.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Cascaded10sPlan)->Unit(benchmark::kMillisecond);

// The stopping trajectory from a pushed state (must fit far inside one 2 ms control step).
void BM_StoppingTrajectoryAfterPush(benchmark::State& state) {
  const FlatConstants k = Robot().flat();
  const AxisState x{0.4, 1.2, 0.03, 0.05, 0.0}, y{0.1, 0.4, -0.01, 0.0, 0.0};
  for (auto _ : state) benchmark::DoNotOptimize(stopping_trajectory(k, PlanarState{x, y}, 0.0873, 0.1745));
}
BENCHMARK(BM_StoppingTrajectoryAfterPush)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace flatnav

BENCHMARK_MAIN();
