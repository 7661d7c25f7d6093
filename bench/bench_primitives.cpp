// Benchmarks of the flat-output core (issues: foundation, core speed). Targets: one axis
// <= 0.2 us (ten conditions), 2-D recovery with lean-limit stretching <= 20 us (medians).
//   build/bench/bench_primitives --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>

#include <random>

#include "flatnav/io/primitive_library_yaml.hpp"
#include "flatnav/primitives/auto_timing.hpp"
#include "flatnav/primitives/chain.hpp"
#include "flatnav/primitives/keyframe.hpp"
#include "flatnav/primitives/lattice.hpp"
#include "flatnav/primitives/planar_extrema.hpp"
#include "flatnav/primitives/robot.hpp"
#include "flatnav/primitives/time_scaling.hpp"

namespace flatnav {
namespace {

AxisProblem all_ten_conditions() {
  AxisProblem p;
  const double start[5] = {0.0, 0.3, 0.01, 0.0, 0.0}, end[5] = {1.5, 0.0, 0.0, 0.0, 0.0};
  const Quantity q[5] = {Quantity::kPosition, Quantity::kVelocity, Quantity::kLean, Quantity::kLeanRate,
                         Quantity::kLeanAccel};
  for (int i = 0; i < 5; ++i) p.add(at_start(q[i], start[i]));
  for (int i = 0; i < 5; ++i) p.add(at_end(q[i], end[i]));
  return p;
}

AxisProblem final_position_free() {
  AxisProblem p;
  const double start[5] = {0.0, 0.8, 0.02, 0.0, 0.0};
  const Quantity q[5] = {Quantity::kPosition, Quantity::kVelocity, Quantity::kLean, Quantity::kLeanRate,
                         Quantity::kLeanAccel};
  for (int i = 0; i < 5; ++i) p.add(at_start(q[i], start[i]));
  for (int i = 1; i < 5; ++i) p.add(at_end(q[i], 0.0));
  return p;
}

void BM_OneAxisAllTenConditions(benchmark::State& state) {
  const FlatConstants k = Robot().flat();
  const AxisProblem p = all_ten_conditions();
  for (auto _ : state) benchmark::DoNotOptimize(solve_segment(k, p, 3.0));
}
BENCHMARK(BM_OneAxisAllTenConditions);

void BM_OneAxisFinalPositionFree(benchmark::State& state) {
  const FlatConstants k = Robot().flat();
  const AxisProblem p = final_position_free();
  for (auto _ : state) benchmark::DoNotOptimize(solve_segment(k, p, 3.0));
}
BENCHMARK(BM_OneAxisFinalPositionFree);

/// The solve flatnav.solve_segment(robot, rest(0, 0), rest(1, 0.5), 2.0) makes from Python (issue #37:
/// the Python call at most 1 us; bench/bench_python.py compares the two).
void BM_PlanarRestToRestFromKeyframes(benchmark::State& state) {
  const FlatConstants k = Robot().flat();
  const Keyframe from{0.0, {KeyframeAxis{0.0, 0.0, 0.0, 0.0, 0.0}, KeyframeAxis{0.0, 0.0, 0.0, 0.0, 0.0}}};
  const Keyframe to{1.0, {KeyframeAxis{1.0, 0.0, 0.0, 0.0, 0.0}, KeyframeAxis{0.5, 0.0, 0.0, 0.0, 0.0}}};
  for (auto _ : state) benchmark::DoNotOptimize(solve_planar(k, planar_problem(from, to), 2.0));
}
BENCHMARK(BM_PlanarRestToRestFromKeyframes);

void BM_TwoAxisRecoveryWithLeanStretch(benchmark::State& state) {
  // Pushed to 1 m/s along x and 0.5 m/s along y with a 2 degree lean; stop wherever, within 5 degrees.
  const FlatConstants k = Robot().flat();
  const Keyframe from{0.0, {KeyframeAxis{0.0, 1.0, 0.0, 0.0, 0.0}, KeyframeAxis{0.0, 0.5, 0.035, 0.0, 0.0}}};
  const Keyframe to{1.0,
                    {KeyframeAxis{std::nullopt, 0.0, 0.0, 0.0, 0.0}, KeyframeAxis{std::nullopt, 0.0, 0.0, 0.0, 0.0}}};
  const PlanarProblem p = planar_problem(from, to);
  double factor = 0.0;
  for (auto _ : state) {
    const StretchResult r = stretch_to_lean_limit(k, p, 1.0, 5.0 * M_PI / 180.0);
    factor = r.stretch_factor;
    benchmark::DoNotOptimize(r);
  }
  state.counters["stretch_factor"] = factor;
}
BENCHMARK(BM_TwoAxisRecoveryWithLeanStretch);

void BM_TwoAxisRestToRestClosedFormStretch(benchmark::State& state) {
  const FlatConstants k = Robot().flat();
  const Keyframe from{0.0, {KeyframeAxis{0.0, 0.0, 0.0, 0.0, 0.0}, KeyframeAxis{0.0, 0.0, 0.0, 0.0, 0.0}}};
  const Keyframe to{1.0, {KeyframeAxis{2.0, 0.0, 0.0, 0.0, 0.0}, KeyframeAxis{1.0, 0.0, 0.0, 0.0, 0.0}}};
  const PlanarProblem p = planar_problem(from, to);
  for (auto _ : state) benchmark::DoNotOptimize(stretch_to_lean_limit(k, p, 3.0, 5.0 * M_PI / 180.0));
}
BENCHMARK(BM_TwoAxisRestToRestClosedFormStretch);

/// Rest at both ends, positions only in between: free interior derivatives.
std::vector<Keyframe> random_waypoints(int segments) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<Keyframe> keyframes;
  double x = 0.0, y = 0.0;
  for (int i = 0; i <= segments; ++i) {
    const bool end = i == 0 || i == segments;
    auto axis = [&](double p) {
      return end ? KeyframeAxis{p, 0.0, 0.0, 0.0, 0.0}
                 : KeyframeAxis{p, std::nullopt, std::nullopt, std::nullopt, std::nullopt};
    };
    keyframes.push_back({double(i), {axis(x), axis(y)}});
    x += 0.5 + u(rng);
    y += u(rng);
  }
  return keyframes;
}

/// Times one chain solve per iteration; "per_segment" is the time per segment.
void time_chain(benchmark::State& state, const std::vector<double>& durations) {
  const FlatConstants k = Robot().flat();
  const int segments = static_cast<int>(durations.size());
  const std::vector<Keyframe> keyframes = random_waypoints(segments);
  ChainSolver solver;  // reused, as the planner and the timing optimizer do
  ChainSolution solution;
  for (auto _ : state) benchmark::DoNotOptimize(solver.solve(k, keyframes, durations, solution));
  state.counters["per_segment"] =
      benchmark::Counter(double(segments), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// Two axes, 1 s segments (target <= 0.3 us per segment at 1,000, and time(10,000) / time(1,000) <= 11).
void BM_ChainTwoAxes(benchmark::State& state) { time_chain(state, std::vector<double>(state.range(0), 1.0)); }
BENCHMARK(BM_ChainTwoAxes)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

// The same with every duration drawn from 0.5-2 s: no two segments share their cost blocks.
void BM_ChainTwoAxesMixedDurations(benchmark::State& state) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> duration(0.5, 2.0);
  std::vector<double> durations(state.range(0));
  for (double& d : durations) d = duration(rng);
  time_chain(state, durations);
}
BENCHMARK(BM_ChainTwoAxesMixedDurations)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

// Automatic timing of a 20-keyframe 2-D chain at the CMU limits (target <= 5 ms).
void BM_AutoTiming20Keyframes(benchmark::State& state) {
  const FlatConstants k = Robot().flat();
  const std::vector<Keyframe> keyframes = random_waypoints(19);
  const AutoTimingOptions options = auto_timing_within({5.0 * M_PI / 180.0, 1.0});
  int evaluations = 0;
  for (auto _ : state) {
    const AutoTimingResult r = auto_time_chain(k, keyframes, options);
    evaluations = r.evaluations;
    benchmark::DoNotOptimize(r);
  }
  state.counters["evaluations"] = evaluations;
}
BENCHMARK(BM_AutoTiming20Keyframes)->Unit(benchmark::kMillisecond);

// The default primitive library on both cores (target <= 1 s).
void BM_GenerateDefaultLibrary(benchmark::State& state) {
  const Robot robot;
  const FlatConstants& k = robot.flat();
  std::size_t count = 0;
  for (auto _ : state) count = generate_library(k, default_lattice(robot.model())).primitives.size();
  state.counters["primitives"] = static_cast<double>(count);
}
BENCHMARK(BM_GenerateDefaultLibrary)->Unit(benchmark::kMillisecond)->UseRealTime();

// The exact maximum combined lean of one segment, over every segment of the default library in
// turn (real lean curves: one peak, two, or at an end).
void BM_MaxCombinedLean(benchmark::State& state) {
  const Robot robot;
  const PrimitiveLibrary library = generate_library(robot.flat(), default_lattice(robot.model()));
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(max_combined_lean_rad(library.primitives[i].segment, robot.flat().gravity_mps2));
    if (++i == library.primitives.size()) i = 0;
  }
  state.counters["segments"] = static_cast<double>(library.primitives.size());
}
BENCHMARK(BM_MaxCombinedLean);

// Online regeneration of one 2-D primitive from an arbitrary measured state (target <= 2 us).
void BM_RegeneratePrimitive(benchmark::State& state) {
  const FlatConstants k = Robot().flat();
  const AxisState x{0.03, 0.55, 0.02, 0.05, 0.1}, y{-0.02, 0.1, -0.01, 0.0, 0.0};
  for (auto _ : state) {
    benchmark::DoNotOptimize(regenerate_primitive(k, PlanarState{x, y}, {1.2, 0.3}, {0.6, 0.0}, 0.0873, 1.0, 2.0));
  }
}
BENCHMARK(BM_RegeneratePrimitive);

}  // namespace
}  // namespace flatnav

BENCHMARK_MAIN();
