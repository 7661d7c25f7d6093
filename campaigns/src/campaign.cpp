#include "flatnav/campaigns/campaign.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <ompl/util/RandomNumbers.h>

#include "flatnav/io/input_checks.hpp"
#include "flatnav/io/input_error.hpp"
#include "flatnav/io/json_line.hpp"
#include "flatnav/io/map_readers.hpp"
#include "flatnav/io/pictures.hpp"
#include "flatnav/io/robot_yaml.hpp"
#include "flatnav/maps/generated_map.hpp"
#include "flatnav/planner/planning_map.hpp"
#include "flatnav/sim/lqr.hpp"
#include "flatnav/trips/trip.hpp"

namespace flatnav {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kDegPerRad = 180.0 / M_PI;

/// The q-quantile (0..1) of the samples, nearest rank; 0 for none.
double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
}

struct NamedMap {
  std::string name;
  std::string source;  ///< The file, or how the map was generated.
  OccupancyGrid grid;
};

TripRecord run_one(const NavigationWorld& world, std::shared_ptr<PlanningWorker> worker, const TripSpec& spec,
                   ControllerKind controller, unsigned seed, bool twin, StepTimes& control_step) {
  TripOptions options;
  options.navigation.planner = closed_loop_planner_options(world.robot());
  options.controller = controller;
  if (!twin) options.pushes = spec.pushes;
  options.seed = seed;
  options.worker = std::move(worker);
  const TripResult r = run_trip(world, spec.start_m, spec.goal_m, options);
  control_step.merge(r.control_step);
  TripRecord t;
  t.spec = spec;
  t.twin = twin;
  t.stops = static_cast<int>(r.stop_reasons.size());
  t.stop_reasons = r.stop_reasons;
  t.planned = r.plan_status == PlanStatus::kOk;
  if (!t.planned) return t;
  t.pushed =
      !twin && std::any_of(spec.pushes.begin(), spec.pushes.end(), [&](const Push& p) { return p.t_s < r.duration_s; });
  t.reached = r.reached(), t.fell = r.fell(), t.collided = r.collided();
  t.max_lean_deg = r.simulation.max_lean_rad * kDegPerRad;
  t.lean_over_plan_deg = r.simulation.max_lean_over_plan_rad * kDegPerRad;
  t.tracking_cm = 100.0 * r.simulation.max_tracking_error_m;
  t.duration_s = r.duration_s;
  t.min_clearance_cm = 100.0 * r.min_clearance_m;
  t.saturated_s = static_cast<double>(r.simulation.saturation.lean_steps) / world.robot().model().control_rate_hz;
  for (const Replan& p : r.replans) {
    t.replan_ms.push_back(p.time_ms);
    if (p.kind == ReplanKind::kSearch && !p.late && std::string(p.reason) == "moving")
      t.moving_search_ms.push_back(p.time_ms);
    else if (p.kind == ReplanKind::kSearch)
      t.search_ms.push_back(p.time_ms);
  }
  return t;
}

std::vector<NamedMap> load_maps(const CampaignSpec& spec) {
  std::vector<NamedMap> maps;
  for (const std::string& path : spec.maps) {
    maps.push_back({std::filesystem::path(path).stem().string(), path, read_map_server(path)});
    if (const std::string why = extent_problem(maps.back().grid, LatticeConfig{}.resolution_m); !why.empty())
      throw InputError("--map", why);
  }
  for (int i = 0; i < spec.rooms; ++i) {
    const std::string name = "generated room " + std::to_string(i + 1);
    maps.push_back(
        {name, name + " (generated_room(" + std::to_string(spec.seed + i) + "))", generated_room(spec.seed + i)});
  }
  return maps;
}

/// Each thread builds its own worlds, and a planning worker for each (its planner's workspaces are
/// built once, not per trip): nothing mutable is shared between threads.
class WorldCache {
 public:
  WorldCache(const Robot& robot, const std::vector<NamedMap>& maps, const PrimitiveLibrary& library)
      : robot_(robot), maps_(maps), library_(library), worlds_(maps.size()), workers_(maps.size()) {}
  ~WorldCache() {
    for (auto& worker : workers_) worker.reset();  // each before its world
  }
  const NavigationWorld& at(int map) {
    if (!worlds_[map]) {
      worlds_[map] = std::make_unique<NavigationWorld>(robot_, maps_[map].grid, library_);
      workers_[map] = make_planning_worker(*worlds_[map], closed_loop_planner_options(robot_));
    }
    return *worlds_[map];
  }
  std::shared_ptr<PlanningWorker> worker(int map) {
    (void)at(map);
    return workers_[map];
  }

 private:
  const Robot robot_;
  const std::vector<NamedMap>& maps_;
  const PrimitiveLibrary& library_;
  std::vector<std::unique_ptr<NavigationWorld>> worlds_;
  std::vector<std::shared_ptr<PlanningWorker>> workers_;
};

struct Job {
  int map, controller;
  const TripSpec* spec;
  bool twin = false;  ///< The spec without its pushes.
  long unit = 0;      ///< The trip unit it belongs to (a trip and its twin share one).
};

void draw_progress(std::size_t done, std::size_t total, int failed, double elapsed_s) {
  constexpr int kWidth = 40;
  const int filled = static_cast<int>(kWidth * done / std::max<std::size_t>(1, total));
  const double eta_s = done == 0 ? 0.0 : elapsed_s * (total - done) / done;
  std::fprintf(stderr, "\r[%s%s] %zu/%zu trips, %d failed, %.0f s, ETA %.0f s ", std::string(filled, '#').c_str(),
               std::string(kWidth - filled, '.').c_str(), done, total, failed, elapsed_s, eta_s);
  std::fflush(stderr);
}

/// Runs the jobs of `mine` (indices into `jobs`) on `threads` threads; records in that order.
std::vector<TripRecord> run_jobs(const Robot& robot, const std::vector<NamedMap>& maps, const PrimitiveLibrary& library,
                                 const std::vector<Job>& jobs, const std::vector<long>& mine,
                                 const std::vector<ControllerKind>& kinds, unsigned seed, int threads, bool progress,
                                 std::vector<StepTimes>& control_steps) {
  std::vector<TripRecord> records(mine.size());
  control_steps.assign(kinds.size(), StepTimes{});
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<int> failed{0};
  std::mutex error_mutex;
  std::exception_ptr error;  // the first exception of any worker, rethrown after the join
  auto worker = [&] {
    WorldCache worlds(robot, maps, library);
    std::vector<StepTimes> steps(kinds.size());
    for (std::size_t i; (i = next++) < mine.size(); ++done) {
      try {
        const Job& job = jobs[static_cast<std::size_t>(mine[i])];
        records[i] = run_one(worlds.at(job.map), worlds.worker(job.map), *job.spec, kinds[job.controller], seed,
                             job.twin, steps[job.controller]);
        records[i].job = mine[i], records[i].map = job.map, records[i].controller = job.controller;
        failed += !records[i].ok();
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = mine.size();  // the others stop after their current trip
      }
    }
    const std::lock_guard<std::mutex> lock(error_mutex);
    for (std::size_t c = 0; c < kinds.size(); ++c) control_steps[c].merge(steps[c]);
  };
  const auto begin = Clock::now();
  std::vector<std::thread> pool;
  for (int j = 0; j < std::max(1, threads); ++j) pool.emplace_back(worker);
  const bool terminal = progress && ::isatty(STDERR_FILENO) != 0;
  const auto elapsed_s = [&] { return std::chrono::duration<double>(Clock::now() - begin).count(); };
  while (done < mine.size() && next < mine.size()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    if (terminal) draw_progress(done, mine.size(), failed, elapsed_s());
  }
  for (std::thread& t : pool) t.join();
  if (terminal) draw_progress(done, mine.size(), failed, elapsed_s()), std::fprintf(stderr, "\n");
  if (error) std::rethrow_exception(error);
  return records;
}

/// The records of one controller (and one map, or every map with map < 0).
std::vector<const TripRecord*> select(const std::vector<TripRecord>& all, int controller, int map = -1) {
  std::vector<const TripRecord*> out;
  for (const TripRecord& r : all) {
    if (!r.twin && r.controller == controller && (map < 0 || r.map == map)) out.push_back(&r);
  }
  return out;
}

template <class F>
std::vector<double> values(const std::vector<const TripRecord*>& records, F&& value, int pushed = -1) {
  std::vector<double> out;
  for (const TripRecord* r : records) {
    if (r->planned && (pushed < 0 || r->pushed == (pushed == 1))) value(*r, out);
  }
  return out;
}

std::vector<double> field(const std::vector<const TripRecord*>& rs, double TripRecord::*member, int pushed = -1) {
  return values(
      rs, [member](const TripRecord& r, std::vector<double>& out) { out.push_back(r.*member); }, pushed);
}

std::vector<double> replans(const std::vector<const TripRecord*>& rs, bool searches_only = false) {
  return values(rs, [searches_only](const TripRecord& r, std::vector<double>& out) {
    const auto& v = searches_only ? r.search_ms : r.replan_ms;
    out.insert(out.end(), v.begin(), v.end());
  });
}

io::JsonLine quantiles(const std::vector<double>& v) {
  io::JsonLine j;
  j.add("n", static_cast<long>(v.size()))
      .add("p50", percentile(v, 0.5))
      .add("p99", percentile(v, 0.99))
      .add("max", percentile(v, 1.0));
  return j;
}

/// A trip (pushed or not) whose footprint came this close to the map without touching it: contacts
/// are rare, so the near misses are what shows whether a change moved the margin.
constexpr double kNearMiss_cm = 5.0;

struct Counts {
  long trips = 0, no_plan = 0, reached = 0, falls = 0, collisions = 0, pushed = 0, near_misses = 0;
};

Counts count(const std::vector<const TripRecord*>& rs) {
  Counts c;
  for (const TripRecord* r : rs) {
    ++c.trips;
    if (!r->planned) {
      ++c.no_plan;
      continue;
    }
    c.reached += r->ok(), c.falls += r->fell, c.collisions += r->collided, c.pushed += r->pushed;
    c.near_misses += !r->collided && r->min_clearance_cm < kNearMiss_cm;
  }
  return c;
}

/// The time each pushed trip lost to its pushes: its duration over its twin's (the same trip unpushed).
std::vector<double> time_lost_s(const std::vector<const TripRecord*>& rs) {
  return values(
      rs,
      [](const TripRecord& r, std::vector<double>& out) {
        if (r.ok() && r.unpushed_duration_s > 0.0) out.push_back(r.duration_s - r.unpushed_duration_s);
      },
      1);
}

std::string summary_line(const std::string& name, const std::vector<const TripRecord*>& rs) {
  const Counts c = count(rs);
  const std::vector<double> over = field(rs, &TripRecord::lean_over_plan_deg, 0),
                            track = field(rs, &TripRecord::tracking_cm, 0);
  const std::vector<double> pushed_lean = field(rs, &TripRecord::max_lean_deg, 1), search = replans(rs, true);
  char line[1024];
  std::snprintf(
      line, sizeof line,
      "%-34s trips %4ld reached %4ld falls %2ld contacts %2ld near %2ld no plan %2ld | unpushed: lean over plan p99 "
      "%.2f max "
      "%.2f deg, tracking p99 %.1f max %.1f cm | pushed %3ld: lean p99 %.1f max %.1f deg, stopped %ld, lost p50 %.1f s "
      "| "
      "searches from rest p90 %.0f ms | trip p50 %.1f s",
      name.c_str(), c.trips, c.reached, c.falls, c.collisions, c.near_misses, c.no_plan, percentile(over, 0.99),
      percentile(over, 1.0), percentile(track, 0.99), percentile(track, 1.0), c.pushed, percentile(pushed_lean, 0.99),
      percentile(pushed_lean, 1.0),
      static_cast<long>(
          std::count_if(rs.begin(), rs.end(), [](const TripRecord* r) { return r->pushed && r->stops > 0; })),
      percentile(time_lost_s(rs), 0.5), percentile(search, 0.9), percentile(field(rs, &TripRecord::duration_s), 0.5));
  return line;
}

/// The campaign's targets per trip: unpushed, the lean limit plus 0.25 deg and 3 cm of tracking; pushed,
/// the emergency lean limit.
struct Targets {
  double unpushed_lean_deg = 0.0, unpushed_tracking_cm = 3.0, emergency_lean_deg = 0.0;
  explicit Targets(const Robot& robot)
      : unpushed_lean_deg(robot.limits().normal.lean_limit_rad * kDegPerRad + 0.25),
        emergency_lean_deg(robot.limits().emergency_lean_rad * kDegPerRad) {}
};

/// How often each reason for a full stop came up.
io::JsonLine stop_reasons(const std::vector<const TripRecord*>& rs) {
  std::map<std::string, long> counts;
  for (const TripRecord* r : rs)
    for (const std::string& why : r->stop_reasons) ++counts[why];
  io::JsonLine j;
  for (const auto& [why, n] : counts) j.add(why, n);
  return j;
}

io::JsonLine step_times(const StepTimes& t) {
  io::JsonLine j;
  j.add("steps", t.count())
      .add("p50", t.percentile_us(0.5))
      .add("p99", t.percentile_us(0.99))
      .add("p999", t.percentile_us(0.999))
      .add("max", t.max_us());
  return j;
}

io::JsonLine controller_summary(const std::vector<const TripRecord*>& rs, const Targets& targets,
                                const StepTimes& control_step) {
  const Counts c = count(rs);
  const std::vector<double> unpushed_lean = field(rs, &TripRecord::max_lean_deg, 0),
                            pushed_lean = field(rs, &TripRecord::max_lean_deg, 1);
  const std::vector<double> track = field(rs, &TripRecord::tracking_cm, 0);
  const double lean_limit_deg = targets.unpushed_lean_deg, emergency_deg = targets.emergency_lean_deg;
  auto share_within = [](const std::vector<double>& v, double limit) {
    return v.empty() ? 1.0
                     : static_cast<double>(std::count_if(v.begin(), v.end(), [&](double x) { return x <= limit; })) /
                           v.size();
  };
  io::JsonLine j;
  j.add("trips", c.trips)
      .add("reached", c.reached)
      .add("falls", c.falls)
      .add("collisions", c.collisions)
      .add("no_plan", c.no_plan);
  j.add("pushed_trips", c.pushed);
  j.add("near_misses_under_5cm", c.near_misses);
  j.add_object("unpushed_lean_over_plan_deg", quantiles(field(rs, &TripRecord::lean_over_plan_deg, 0)));
  j.add_object("unpushed_max_lean_deg", quantiles(unpushed_lean));
  j.add_object("unpushed_tracking_error_cm", quantiles(track));
  j.add_object("pushed_max_lean_deg", quantiles(pushed_lean));
  j.add_object("pushed_tracking_error_cm", quantiles(field(rs, &TripRecord::tracking_cm, 1)));
  j.add_object("replan_ms", quantiles(replans(rs)));
  j.add("search_from_rest_p90_ms", percentile(replans(rs, true), 0.9));
  j.add_object("duration_s", quantiles(field(rs, &TripRecord::duration_s)));
  j.add_object("lean_command_saturated_s", quantiles(field(rs, &TripRecord::saturated_s)));
  j.add("unpushed_share_within_lean_limit_plus_0.25_deg", share_within(unpushed_lean, lean_limit_deg));
  j.add("unpushed_replans", static_cast<long>(values(
                                                  rs,
                                                  [](const TripRecord& r, std::vector<double>& out) {
                                                    out.insert(out.end(), r.replan_ms.begin(), r.replan_ms.end());
                                                  },
                                                  0)
                                                  .size()));
  j.add("unpushed_share_within_3cm", share_within(track, targets.unpushed_tracking_cm));
  j.add("pushed_share_within_emergency_limit", share_within(pushed_lean, emergency_deg));
  const long pushed_with_stops = static_cast<long>(values(
                                                       rs,
                                                       [](const TripRecord& r, std::vector<double>& out) {
                                                         if (r.stops > 0) out.push_back(1.0);
                                                       },
                                                       1)
                                                       .size());
  j.add("pushed_trips_with_stops", pushed_with_stops);
  j.add("pushed_share_with_stops", c.pushed ? static_cast<double>(pushed_with_stops) / c.pushed : 0.0);
  j.add("stops", static_cast<long>(values(rs, [](const TripRecord& r, std::vector<double>& out) {
                                     out.insert(out.end(), r.stops, 1.0);
                                   }).size()));
  j.add_object("stop_reasons", stop_reasons(rs));
  j.add_object("time_lost_to_push_s", quantiles(time_lost_s(rs)));
  j.add("time_lost_to_push_median_s", percentile(time_lost_s(rs), 0.5));
  const std::vector<double> moving = values(rs, [](const TripRecord& r, std::vector<double>& out) {
    out.insert(out.end(), r.moving_search_ms.begin(), r.moving_search_ms.end());
  });
  j.add_object("moving_search_ms", quantiles(moving));
  j.add("moving_search_p90_ms", percentile(moving, 0.9));
  j.add_object("control_step_us", step_times(control_step));
  return j;
}

/// The campaign's figures per controller, as its picture shows them.
io::CampaignPicture campaign_picture(const std::vector<TripRecord>& records, const std::vector<std::string>& names,
                                     std::size_t map_count, const Robot& robot) {
  io::CampaignPicture picture;
  picture.title = "closed-loop campaign: " + std::to_string(select(records, 0).size()) + " trips per controller over " +
                  std::to_string(map_count) + " maps";
  picture.controllers = names;
  for (std::size_t c = 0; c < names.size(); ++c) {
    const auto rs = select(records, static_cast<int>(c));
    picture.lean_over_plan_deg.push_back(field(rs, &TripRecord::lean_over_plan_deg, 0));
    picture.tracking_cm.push_back(field(rs, &TripRecord::tracking_cm, 0));
    picture.pushed_lean_deg.push_back(field(rs, &TripRecord::max_lean_deg, 1));
    picture.replan_ms.push_back(replans(rs));
    picture.duration_s.push_back(field(rs, &TripRecord::duration_s));
  }
  const Targets targets(robot);
  picture.lean_over_plan_limit_deg = targets.unpushed_lean_deg - robot.limits().normal.lean_limit_rad * kDegPerRad;
  picture.tracking_target_cm = targets.unpushed_tracking_cm;
  picture.emergency_lean_deg = targets.emergency_lean_deg;
  return picture;
}

/// The trip as `flatnav run` arguments, to replay it on a map file (a generated room has none). The
/// replay plans and re-plans against the wall clock, as the campaign does, so a trip near a budget
/// may go differently.
std::string replay(const char* what, const TripRecord& r, const std::vector<std::string>& sources,
                   const std::vector<std::string>& names, const char* outcome) {
  char text[512];
  std::snprintf(text, sizeof text, "  %s %s on %s: --controller %s --start %.17g,%.17g --goal %.17g,%.17g", what,
                names[r.controller].c_str(), sources[r.map].c_str(), names[r.controller].c_str(), r.spec.start_m[0],
                r.spec.start_m[1], r.spec.goal_m[0], r.spec.goal_m[1]);
  std::string out = text;
  for (const Push& p : r.spec.pushes) {
    std::snprintf(text, sizeof text, " --push %.17g,%.17g,%.17g", p.t_s, p.vx_mps, p.vy_mps);
    out += text;
  }
  return out + " (" + outcome + ")";
}

/// Lists the trips that failed or missed a target, each as a `flatnav run` replay.
std::vector<std::string> failures(const std::vector<TripRecord>& records, const std::vector<std::string>& sources,
                                  const std::vector<std::string>& names, const Targets& targets) {
  std::vector<std::string> out;
  for (const TripRecord& r : records) {
    if (!r.ok()) {
      out.push_back(replay("FAILED", r, sources, names,
                           !r.planned   ? "no first plan"
                           : r.fell     ? "fell"
                           : r.collided ? "contact"
                                        : "not reached"));
    } else if (r.pushed && r.max_lean_deg > targets.emergency_lean_deg) {
      const std::string lean = "leaned " + std::to_string(r.max_lean_deg) + " deg";
      out.push_back(replay("PAST THE EMERGENCY LEAN", r, sources, names, lean.c_str()));
    } else if (!r.pushed &&
               (r.max_lean_deg > targets.unpushed_lean_deg || r.tracking_cm > targets.unpushed_tracking_cm)) {
      const std::string missed =
          "leaned " + std::to_string(r.max_lean_deg) + " deg, tracked to " + std::to_string(r.tracking_cm) + " cm";
      out.push_back(replay("PAST AN UNPUSHED TARGET", r, sources, names, missed.c_str()));
    }
  }
  return out;
}

std::vector<ControllerKind> controller_kinds(const CampaignSpec& spec) {
  std::vector<ControllerKind> kinds;
  for (const std::string& name : spec.controllers) kinds.push_back(io::parse_controller(name, "--controllers"));
  return kinds;
}

void check(const CampaignSpec& spec, const CampaignShard& shard, int threads) {
  // Counts bounded where they are read, so that nothing computed from them overflows or floods memory.
  if (spec.trips < 1 || spec.trips > 1'000'000) throw InputError("--trips", "must be from 1 to 1,000,000");
  if (spec.rooms < 0 || spec.rooms > 100) throw InputError("--rooms", "must be from 0 to 100");
  if (threads < 1 || threads > 256) throw InputError("--jobs", "must be from 1 to 256");
  if (spec.controllers.empty()) throw InputError("--controllers", "give at least one");
  if (shard.count < 1 || shard.count > 100'000 || shard.index < 1 || shard.index > shard.count)
    throw InputError("--shard", "must be K/N with 1 <= K <= N <= 100000");
  if (spec.maps.empty() && spec.rooms == 0) throw InputError("--map", "no maps: give --map or --rooms");
}

}  // namespace

CampaignShardResult run_campaign_shard(const CampaignSpec& spec, const CampaignShard& shard, int threads,
                                       bool progress) {
  check(spec, shard, threads);
  const std::vector<ControllerKind> kinds = controller_kinds(spec);
  const Robot robot = load_robot(spec.robot_path);
  if (lqr_design(robot).status != DareStatus::kConverged)
    throw InputError("--robot", "the lqr_* weights have no stabilizing LQR design");
  const std::vector<NamedMap> maps = load_maps(spec);
  ompl::RNG::setSeed(spec.seed);  // the OMPL fallback's sampling, seeded like everything else

  const PrimitiveLibrary library = generate_library(robot.flat(), default_lattice(robot.model()));
  // The same trips for every controller: per map its share of the trips, seeded.
  std::vector<std::vector<TripSpec>> specs;
  for (std::size_t m = 0; m < maps.size(); ++m) {
    const int share =
        spec.trips / static_cast<int>(maps.size()) + (static_cast<int>(m) < spec.trips % static_cast<int>(maps.size()));
    const NavigationWorld world(robot, maps[m].grid, library);
    specs.push_back(random_trips(world, share, spec.seed + static_cast<unsigned>(m)));
  }
  std::vector<Job> jobs;
  long unit = 0;
  for (std::size_t c = 0; c < kinds.size(); ++c) {
    for (std::size_t m = 0; m < maps.size(); ++m) {
      for (const TripSpec& trip : specs[m]) {
        jobs.push_back({static_cast<int>(m), static_cast<int>(c), &trip, false, unit});
        if (!trip.pushes.empty()) jobs.push_back({static_cast<int>(m), static_cast<int>(c), &trip, true, unit});
        ++unit;
      }
    }
  }
  std::vector<long> mine;
  for (std::size_t i = 0; i < jobs.size(); ++i)
    if (jobs[i].unit % shard.count == shard.index - 1) mine.push_back(static_cast<long>(i));
  CampaignShardResult out;
  out.spec = spec, out.shard = shard, out.threads = threads;
  out.total_jobs = static_cast<long>(jobs.size());
  for (const NamedMap& m : maps) out.map_names.push_back(m.name), out.map_sources.push_back(m.source);
  const auto begin = Clock::now();
  out.records = run_jobs(robot, maps, library, jobs, mine, kinds, spec.seed, threads, progress, out.control_steps);
  out.wall_s = std::chrono::duration<double>(Clock::now() - begin).count();
  return out;
}

namespace {

bool same_campaign(const CampaignSpec& a, const CampaignSpec& b) {
  return a.trips == b.trips && a.seed == b.seed && a.controllers == b.controllers && a.maps == b.maps &&
         a.rooms == b.rooms && a.robot_path == b.robot_path;
}

/// Every job of the campaign once, in job order, from a whole set of its shards.
std::vector<TripRecord> all_records(const std::vector<CampaignShardResult>& shards) {
  if (shards.empty()) throw InputError("--merge", "no shards");
  const CampaignShardResult& first = shards.front();
  std::vector<char> seen(static_cast<std::size_t>(first.shard.count), 0);
  std::vector<TripRecord> records(static_cast<std::size_t>(first.total_jobs));
  std::vector<char> filled(records.size(), 0);
  for (const CampaignShardResult& s : shards) {
    if (!same_campaign(s.spec, first.spec) || s.shard.count != first.shard.count || s.total_jobs != first.total_jobs)
      throw InputError("--merge", "the shards are of different campaigns (or splits)");
    if (s.shard.index < 1 || s.shard.index > s.shard.count || seen[std::size_t(s.shard.index - 1)]++)
      throw InputError("--merge", "shard " + std::to_string(s.shard.index) + "/" + std::to_string(s.shard.count) +
                                      " is there twice (or out of range)");
    for (const TripRecord& r : s.records) {
      if (r.job < 0 || r.job >= first.total_jobs || filled[std::size_t(r.job)]++)
        throw InputError("--merge", "a trip of the campaign is there twice (or out of range)");
      records[std::size_t(r.job)] = r;
    }
  }
  for (std::size_t k = 0; k < seen.size(); ++k)
    if (!seen[k])
      throw InputError("--merge",
                       "shard " + std::to_string(k + 1) + "/" + std::to_string(first.shard.count) + " is missing");
  if (std::find(filled.begin(), filled.end(), 0) != filled.end())
    throw InputError("--merge", "the shards do not hold every trip of the campaign");
  // Each pushed trip's twin follows it in the job list.
  for (std::size_t i = 0; i + 1 < records.size(); ++i) {
    if (!records[i].twin && records[i + 1].twin)
      records[i].unpushed_duration_s = records[i + 1].ok() ? records[i + 1].duration_s : 0.0;
  }
  return records;
}

}  // namespace

CampaignReport merge_campaign(const std::vector<CampaignShardResult>& shards) {
  const std::vector<TripRecord> records = all_records(shards);
  const CampaignShardResult& first = shards.front();
  const CampaignSpec& spec = first.spec;
  const Robot robot = load_robot(spec.robot_path);
  const std::size_t kinds = spec.controllers.size();
  std::vector<StepTimes> control_steps(kinds);
  double wall_s = 0.0, core_s = 0.0;
  int threads = 0;
  for (const CampaignShardResult& s : shards) {
    for (std::size_t c = 0; c < kinds && c < s.control_steps.size(); ++c) control_steps[c].merge(s.control_steps[c]);
    wall_s = std::max(wall_s, s.wall_s), core_s += s.wall_s * s.threads, threads += s.threads;
  }
  CampaignReport report;
  report.jobs = static_cast<long>(records.size());
  report.wall_s = wall_s, report.threads = threads;
  report.trips_per_core_s = core_s > 0.0 ? static_cast<double>(records.size()) / core_s : 0.0;
  io::JsonLine summary, per_controller;
  report.all_ok = true;
  const Targets targets(robot);
  for (std::size_t c = 0; c < kinds; ++c) {
    for (std::size_t m = 0; m < first.map_names.size(); ++m)
      report.lines.push_back(summary_line(spec.controllers[c] + " / " + first.map_names[m],
                                          select(records, static_cast<int>(c), static_cast<int>(m))));
    const auto rs = select(records, static_cast<int>(c));
    report.lines.push_back(summary_line(spec.controllers[c] + " / all maps", rs));
    per_controller.add_object(spec.controllers[c], controller_summary(rs, targets, control_steps[c]));
    const Counts n = count(rs);
    report.all_ok = report.all_ok && n.reached == n.trips;
  }
  report.failures = failures(records, first.map_sources, spec.controllers, targets);
  summary.add("trips_per_controller", static_cast<long>(select(records, 0).size()))
      .add("maps", static_cast<long>(first.map_names.size()))
      .add("seed", static_cast<long>(spec.seed))
      .add("jobs", static_cast<long>(threads))
      .add("wall_s", wall_s)
      .add("lean_limit_deg", robot.limits().normal.lean_limit_rad * kDegPerRad)
      .add("emergency_lean_limit_deg", robot.limits().emergency_lean_rad * kDegPerRad)
      .add_object("controllers", per_controller);
  report.json = summary.str();
  report.svg = io::campaign_svg(campaign_picture(records, spec.controllers, first.map_names.size(), robot));
  return report;
}

std::vector<std::string> campaign_timing_keys() {
  return {
      "jobs",           "wall_s", "replan_ms", "search_from_rest_p90_ms", "moving_search_ms", "moving_search_p90_ms",
      "control_step_us"};
}

}  // namespace flatnav
