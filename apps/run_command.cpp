#include "run_command.hpp"

#include "flatnav/io/output_files.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <ostream>

#include "common.hpp"
#include "flatnav/io/input_error.hpp"
#include "flatnav/io/json_line.hpp"
#include "flatnav/io/log_csv.hpp"
#include "flatnav/io/map_readers.hpp"
#include "flatnav/io/map_view.hpp"
#include "flatnav/io/primitive_library_yaml.hpp"
#include "flatnav/io/robot_yaml.hpp"
#include "flatnav/io/svg_plot.hpp"
#include "flatnav/io/trajectory_csv.hpp"
#include "flatnav/io/trip_bag.hpp"
#include "flatnav/io/trip_svg.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav::apps {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;
// The demo of `flatnav run` with no map: corner to far aisle of the bundled depot, pushed on the way.
constexpr const char* kDemoStart = "2.5,2";
constexpr const char* kDemoGoal = "25,7.3";
constexpr const char* kDemoPush = "8,0.3,-0.2";

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// The trip as the bag and the picture take it: plain data that refers to `world` and `trip`.
io::TripRecord trip_record(const NavigationWorld& world, const TripResult& trip, const std::vector<Push>& pushes) {
  io::TripRecord record;
  record.grid = &world.grid();
  record.field = &world.field();
  record.constants = world.constants();
  record.limits = world.limits();
  record.footprint_radius_m = world.robot().footprint_radius_m();
  record.log = &trip.simulation.log;
  record.events.push_back({0.0, {}, "plan ok", &trip.first_plan, trip.first_plan_ms});
  if (!trip.simulation.log.empty())
    record.events.front().position_m = {trip.simulation.log.front().x.x_m, trip.simulation.log.front().y.x_m};
  for (std::size_t i = 0; i < trip.replans.size(); ++i) {
    const Replan& r = trip.replans[i];
    record.events.push_back({r.t_s, r.position_m, std::string(to_string(r.kind)) + " " + r.status_text(),
                             r.ok() ? &trip.replan_plans[i] : nullptr, r.time_ms});
  }
  record.pushes = pushes;
  record.duration_s = trip.duration_s;
  record.verdict = trip.fell()       ? "fell"
                   : trip.collided() ? "collided"
                   : trip.reached()  ? "reached the goal"
                                     : "did not reach the goal";
  return record;
}

/// The report's files, checked together before any work: none may be an input or another's path.
/// Files inside a folder that does not exist yet are checked once the run creates it.
void check_report_outputs(const std::filesystem::path& dir, const std::vector<std::string>& report,
                          const std::string& svg_option, const std::string& bag_path,
                          const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  const bool dir_exists = fs::is_directory(dir);
  std::error_code ec;
  const auto canonical = [&](const fs::path& p) { return fs::weakly_canonical(fs::absolute(p), ec); };
  std::vector<io::OutputPath> outputs;
  if (dir_exists) outputs = {{"--out-dir", report[0]}, {"--out-dir", report[1]}};
  // A file the user may place elsewhere (the picture, the bag): not one of the report's first
  // `others` files.
  const auto placed = [&](const std::string& option, const std::string& path, std::size_t others) {
    const fs::path p = canonical(path);
    for (std::size_t i = 0; i < others; ++i) {
      if (p == canonical(report[i]))
        throw InputError(option, path + " is also the run's " + fs::path(report[i]).filename().string());
    }
    if (dir_exists || p.parent_path() != canonical(dir)) outputs.push_back({option, path});
  };
  placed(svg_option.empty() ? "--out-dir" : "--svg", report[2], 2);
  if (!bag_path.empty()) placed("--bag", bag_path, report.size());
  io::check_outputs(outputs, inputs);
}

}  // namespace

int run_run(const RunOptions& options, std::ostream& out, std::ostream& err) {
  const bool demo = options.map_path.empty();
  if (!demo && (options.start.empty() || options.goal.empty())) {
    throw InputError("--map", "a map needs --start and --goal (without --map the bundled demo runs)");
  }
  const std::string map_path = demo ? bundled_file("maps/depot.yaml") : options.map_path;
  if (map_path.empty()) throw InputError("flatnav run", "the bundled map config/maps/depot.yaml is not installed");
  // Pictures and messages name the map as the user gave it, never a path the user did not type.
  const std::string map_name = demo ? std::string("the bundled depot map") : options.map_path;
  // The report is one set of files in one folder: checked before any work, written together.
  const std::filesystem::path dir(options.out_dir);
  const std::vector<std::string> report{(dir / "plan.csv").string(), (dir / "simulation.csv").string(),
                                        options.svg_path.empty() ? (dir / "run.svg").string() : options.svg_path};
  check_out_folder(dir, options.out_dir);
  std::vector<std::string> inputs = map_files(map_path);
  inputs.insert(inputs.end(), {options.robot_path, options.primitives_path});
  check_report_outputs(dir, report, options.svg_path, options.bag_path, inputs);
  const double start_wall_s =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const Robot robot = load_robot(options.robot_path);
  const FlatConstants& k = robot.flat();
  TripOptions trip_options;
  trip_options.navigation.planner = closed_loop_planner_options(robot);  // the braking margin from this robot's limits
  trip_options.controller = parse_controller(options.controller);
  if (trip_options.controller == ControllerKind::kFeedforward) {
    throw InputError("--controller",
                     "feedforward has no feedback and cannot re-plan: use cascaded, inverse-dynamics or lqr");
  }
  require_non_negative("--imu-noise-deg", options.imu_noise_deg);
  require_seed_has_noise(options.seed, options.imu_noise_deg);
  trip_options.seed = options.seed.value_or(trip_options.seed);
  trip_options.imu_noise_rad = options.imu_noise_deg / kDegPerRad;
  require_positive("--time-budget-ms", options.time_budget_ms);
  trip_options.navigation.termination.time_budget_ms = options.time_budget_ms;
  std::vector<std::string> pushes = options.pushes;
  // The demo's push belongs to the demo's own trip: a trip of the user's on the bundled map has none.
  if (demo && pushes.empty() && options.start.empty() && options.goal.empty()) pushes.push_back(kDemoPush);
  for (const std::string& p : pushes) {
    trip_options.pushes.push_back(parse_push(p));
    const double t_s = trip_options.pushes.back().t_s;
    if (t_s < 0.0) throw InputError("--push", "at a negative time: the trip starts at t = 0");
    if (t_s > trip_options.max_duration_s) {
      char text[160];
      std::snprintf(text, sizeof text, "at t = %.6g s, after every trip has ended (a trip is given up at %.6g s)", t_s,
                    trip_options.max_duration_s);
      throw InputError("--push", text);
    }
  }
  const auto [sx, sy] = parse_pair(demo && options.start.empty() ? kDemoStart : options.start, "--start");
  const auto [gx, gy] = parse_pair(demo && options.goal.empty() ? kDemoGoal : options.goal, "--goal");

  PrimitiveLibrary library = load_library(options.primitives_path, robot);
  OccupancyGrid grid = load_map(map_path, robot.model(), {});
  require_plannable_extent(grid, library.lattice.resolution_m, "--map");
  require_on_map(grid, sx, sy, "--start");
  require_on_map(grid, gx, gy, "--goal");
  const NavigationWorld world(robot, std::move(grid), std::move(library));
  const TripResult trip = run_trip(world, {sx, sy}, {gx, gy}, trip_options);
  io::JsonLine json;
  if (trip.plan_status != PlanStatus::kOk) {
    std::string reason = to_string(trip.plan_status);
    const bool start = trip.plan_status == PlanStatus::kStartInCollision,
               goal = trip.plan_status == PlanStatus::kGoalInCollision;
    const std::array<double, 2> p = start ? std::array<double, 2>{sx, sy} : std::array<double, 2>{gx, gy};
    if ((start || goal) && world.field().footprint_free(p[0], p[1], robot.footprint_radius_m())) {
      reason += " (within the " +
                std::to_string(std::lround((world.planning_radius_m() - robot.footprint_radius_m()) * 100)) +
                " cm tracking margin of an obstacle: the loop keeps plans that far off)";
    }
    json.add("reached", false).add("status", std::string("no_path")).add("reason", reason);
    out << json.str() << "\n";
    // No run, no report: an earlier run's file at any path this run names (the CSVs, the picture,
    // the bag) must not pass for this one's.
    std::vector<std::string> named = report;
    if (!options.bag_path.empty()) named.push_back(options.bag_path);
    for (const std::string& path : named) io::remove_output(path);
    err << "flatnav run: no path: " << reason << "\n";
    return 1;
  }
  std::vector<double> replan_ms;
  std::vector<double> response_ms;  // the immediate answers to a push: rejoin or stop
  std::vector<io::JsonLine> replan_events;
  long rejoined = 0, brakes = 0, searches = 0;
  for (const Replan& r : trip.replans) {
    replan_ms.push_back(r.time_ms);
    if (r.kind != ReplanKind::kSearch) response_ms.push_back(r.time_ms);
    rejoined += r.kind == ReplanKind::kRejoin, brakes += r.kind == ReplanKind::kStop,
        searches += r.kind == ReplanKind::kSearch;
    io::JsonLine event;
    event.add("t_s", r.t_s)
        .add("kind", std::string(to_string(r.kind)))
        .add("reason", std::string(r.reason))
        .add("status", std::string(r.status_text()))
        .add("time_ms", r.time_ms);
    replan_events.push_back(event);
  }
  // Everything is rendered before anything is written, and the three files are replaced together.
  const auto plan_samples = sample_trajectory(k, trip.first_plan, robot.control_period_s());
  const io::TripRecord record = trip_record(world, trip, trip_options.pushes);
  const std::string svg = io::trip_svg("flatnav run on " + map_name, record);
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) throw InputError(options.out_dir, "cannot create the output folder: " + error.message());
  io::OutputSet files;
  files.add(report[0], [&](std::FILE* f) { write_trajectory_csv(f, plan_samples); });
  files.add(report[1], [&](std::FILE* f) { write_simulation_log_csv(f, trip.simulation.log); });
  files.add_text(report[2], svg);
  if (!options.bag_path.empty()) files.add_text(options.bag_path, io::trip_bag(record, start_wall_s));
  files.commit();
  json.add("reached", trip.reached())
      .add("fell", trip.fell())
      .add("diverged", trip.simulation.diverged)
      .add("collided", trip.collided())
      .add("replans", static_cast<long>(trip.replans.size()))
      .add("rejoined", rejoined)
      .add("brakes", brakes)
      .add("stops", static_cast<long>(trip.stop_reasons.size()))
      .add_strings("stop_reasons", trip.stop_reasons)
      .add("searches", searches)
      .add("duration_s", trip.duration_s)
      .add("final_error_m", trip.final_error_m)
      .add("min_clearance_m", trip.min_clearance_m)
      .add("max_lean_deg", trip.simulation.max_lean_rad * kDegPerRad)
      .add("lean_command_saturated_s", trip.simulation.saturation.lean_steps / robot.model().control_rate_hz)
      .add("torque_saturated_s", trip.simulation.saturation.torque_steps / robot.model().control_rate_hz)
      .add("planning_time_ms", trip.planning_time_ms)
      .add("first_plan_ms", trip.first_plan_ms)
      .add_array("replan_ms", replan_ms)
      .add("median_response_ms", median(response_ms))
      .add_objects("replan_events", replan_events)
      .add("control_steps", trip.control_step.count())
      .add("control_step_us_p50", trip.control_step.percentile_us(0.5))
      .add("control_step_us_p999", trip.control_step.percentile_us(0.999))
      .add("control_step_us_max", trip.control_step.max_us())
      .add("map_setup_ms", world.setup_ms())
      .add("out_dir", options.out_dir)
      .add("svg", report[2]);
  long applied = 0;
  for (const Push& p : trip_options.pushes) applied += p.t_s <= trip.duration_s;
  json.add("pushes_applied", applied);
  if (!options.bag_path.empty()) json.add("bag", options.bag_path);
  out << json.str() << "\n";
  if (applied < static_cast<long>(trip_options.pushes.size())) {
    err << "flatnav run: warning: " << trip_options.pushes.size() - applied << " push(es) came after the trip ended at "
        << trip.duration_s << " s and were not applied\n";
  }
  if (!trip.reached() || trip.collided()) {
    err << "flatnav run: the robot "
        << (trip.fell()       ? "fell"
            : trip.collided() ? "touched an obstacle"
                              : "did not reach the goal")
        << " (report in " << options.out_dir << ")\n";
    return 1;
  }
  return 0;
}

}  // namespace flatnav::apps
