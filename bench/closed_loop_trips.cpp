// The closed-loop campaign (issue: closed loop): seeded random trips on the
// real maps (tests/data/maps) and on generated rooms, some pushed, each planned,
// executed in the simulation with re-planning, and checked from the log
// against the map. Prints one line per map and a total: trips, reached, falls,
// collisions, median and p90 re-plan time, median trip duration.
//   build/bench/closed_loop_trips [TRIPS_PER_MAP] [SEED] [MAP_NAME_PART]     (default 50, 7, all maps)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <ompl/util/Console.h>

#include "flatnav/nav/random_trips.hpp"
#include "flatnav/maps/generated_map.hpp"
#include "flatnav/maps/io/map_readers.hpp"
#include "flatnav/primitives/io/primitive_library_yaml.hpp"
#include "bench_stats.hpp"

namespace {

using flatnav::bench::percentile;

struct Tally {
  int trips = 0, reached = 0, falls = 0, collisions = 0, no_plan = 0;
  double max_lean_deg = 0.0;
  std::vector<double> replan_ms, rejoin_ms, search_ms, durations_s;  // rejoin_ms: rejoins and stops; search_ms: from rest
  void add(const Tally& o) {
    max_lean_deg = std::max(max_lean_deg, o.max_lean_deg);
    trips += o.trips, reached += o.reached, falls += o.falls, collisions += o.collisions, no_plan += o.no_plan;
    replan_ms.insert(replan_ms.end(), o.replan_ms.begin(), o.replan_ms.end());
    rejoin_ms.insert(rejoin_ms.end(), o.rejoin_ms.begin(), o.rejoin_ms.end());
    search_ms.insert(search_ms.end(), o.search_ms.begin(), o.search_ms.end());
    durations_s.insert(durations_s.end(), o.durations_s.begin(), o.durations_s.end());
  }
  void print(const std::string& name) const {
    std::printf("%-22s trips %4d  reached %4d  falls %2d  collisions %2d  no first plan %2d  re-plans %4zu "
                "(median %.3f ms, p90 %.3f ms; responses to a push (rejoin or stop) %zu, median %.3f ms; searches from rest %zu, "
                "median %.1f ms, p90 %.1f ms)  median trip %.1f s  max lean %.1f deg\n",
                name.c_str(), trips, reached, falls, collisions, no_plan, replan_ms.size(), percentile(replan_ms, 0.5),
                percentile(replan_ms, 0.9), rejoin_ms.size(), percentile(rejoin_ms, 0.5), search_ms.size(),
                percentile(search_ms, 0.5), percentile(search_ms, 0.9), percentile(durations_s, 0.5), max_lean_deg);
  }
};

Tally campaign(const flatnav::NavigationWorld& world, int trips, unsigned seed) {
  Tally tally;
  for (const auto& spec : flatnav::random_trips(world, trips, seed)) {
    flatnav::TripOptions options;
    options.pushes = spec.pushes;
    options.seed = seed;
    const flatnav::TripResult r = flatnav::run_trip(world, spec.start_m, spec.goal_m, options);
    ++tally.trips;
    if (r.plan_status != flatnav::PlanStatus::kOk) {
      std::fprintf(stderr, "  NO PLAN %.2f,%.2f -> %.2f,%.2f: %s\n", spec.start_m[0], spec.start_m[1], spec.goal_m[0],
                   spec.goal_m[1], flatnav::to_string(r.plan_status));
      ++tally.no_plan;
      continue;
    }
    tally.reached += r.reached && !r.fell && !r.collided;
    tally.falls += r.fell;
    tally.collisions += r.collided;
    tally.durations_s.push_back(r.duration_s);
    tally.max_lean_deg = std::max(tally.max_lean_deg, r.simulation.max_lean_rad * 180.0 / M_PI);
    for (const auto& p : r.replans) {
      tally.replan_ms.push_back(p.time_ms);
      (p.kind == flatnav::ReplanKind::kSearch ? tally.search_ms : tally.rejoin_ms).push_back(p.time_ms);
    }
    if (!r.reached || r.fell || r.collided) {
      std::fprintf(stderr, "  FAILED trip --start %.17g,%.17g --goal %.17g,%.17g (%zu pushes): reached %d fell %d collided %d\n",
                   spec.start_m[0], spec.start_m[1], spec.goal_m[0], spec.goal_m[1], spec.pushes.size(), r.reached,
                   r.fell, r.collided);
      for (const auto& p : spec.pushes) std::fprintf(stderr, "    --push %.17g,%.17g,%.17g\n", p.t_s, p.vx_mps, p.vy_mps);
      std::fprintf(stderr, "    duration %.1f s, first plan %.1f s, %zu re-plans, final error %.2f m\n", r.duration_s, r.first_plan.duration_s(), r.replans.size(), r.final_error_m);
    }
  }
  return tally;
}

}  // namespace

int main(int argc, char** argv) {
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  const int trips = argc > 1 ? std::atoi(argv[1]) : 50;
  const unsigned seed = argc > 2 ? static_cast<unsigned>(std::atoi(argv[2])) : 7u;
  const flatnav::RobotModel robot;
  const flatnav::FlatConstants k = flatnav::flat_constants(robot);
  const flatnav::PrimitiveLibrary library = flatnav::generate_library(k, flatnav::default_lattice(robot));
  std::vector<std::pair<std::string, flatnav::OccupancyGrid>> maps;
  maps.emplace_back("depot (bundled)", flatnav::read_map_server(FLATNAV_SOURCE_DIR "/config/maps/depot.yaml"));
  for (const char* name : {"warehouse.yaml", "100by100_15.yaml"}) {
    const std::string path = std::string(FLATNAV_SOURCE_DIR "/tests/data/maps/") + name;
    if (std::filesystem::exists(path)) maps.emplace_back(name, flatnav::read_map_server(path));
  }
  maps.emplace_back("generated room", flatnav::generated_room(seed));
  Tally total;
  const std::string only = argc > 3 ? argv[3] : "";
  for (auto& [name, grid] : maps) {
    if (name.find(only) == std::string::npos) continue;
    const flatnav::NavigationWorld world(robot, std::move(grid), library);
    const Tally t = campaign(world, trips, seed);
    t.print(name);
    total.add(t);
  }
  total.print("all maps");
  return total.reached == total.trips ? 0 : 1;
}
