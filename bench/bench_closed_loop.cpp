// Re-planning from a pushed state (issue: closed loop): the response the loop
// computes the control step it notices a push — rejoin the plan with one
// regenerated segment, else a map-checked stopping trajectory — must fit in
// one 2 ms control step. 64 pushed states along a plan on the bundled depot
// map: the plan's state at 64 instants with 0.3 m/s added in 64 directions and
// 5 cm of drift, as the loop sees them (lean acceleration unmeasured).
//   build/bench/bench_closed_loop --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>

#include "flatnav/nav/random_trips.hpp"
#include "flatnav/io/map_readers.hpp"
#include "flatnav/io/primitive_library_yaml.hpp"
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

}  // namespace
}  // namespace flatnav

BENCHMARK_MAIN();
