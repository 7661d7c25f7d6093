#include "plan_command.hpp"

#include "flatnav/io/output_files.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <optional>
#include <ostream>

#include "common.hpp"
#include "flatnav/io/input_error.hpp"
#include "flatnav/io/json_line.hpp"
#include "flatnav/io/map_cache.hpp"
#include "flatnav/io/map_readers.hpp"
#include "flatnav/io/map_view.hpp"
#include "flatnav/io/pictures.hpp"
#include "flatnav/io/primitive_library_yaml.hpp"
#include "flatnav/io/robot_yaml.hpp"
#include "flatnav/io/svg_plot.hpp"
#include "flatnav/io/trajectory_csv.hpp"
#include "flatnav/planner/ompl_keyframes.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav::apps {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

void check_planner_options(const PlanOptions& options) {
  if (options.planner != "lattice" &&
      !(options.planner.rfind("ompl-", 0) == 0 && parse_ompl_source(options.planner.substr(5)))) {
    throw InputError("--planner",
                     "expected lattice, ompl-rrtconnect, ompl-bitstar or ompl-prmstar, not '" + options.planner + "'");
  }
  // Options that only the lattice uses are refused with OMPL, where they would have no effect.
  const bool lattice = options.planner == "lattice";
  if (options.anytime && !lattice) throw InputError("--anytime", "applies to --planner lattice only");
  if (options.heuristic_weight && !lattice) throw InputError("--weight", "applies to --planner lattice only");
  if (!options.primitives_path.empty() && !lattice)
    throw InputError("--primitives", "applies to --planner lattice only");
  require_positive("--time-budget-ms", options.time_budget_ms);
  require_non_negative("--margin", options.margin_m);
  const double spacing = options.keyframe_spacing_m;
  if (!std::isfinite(spacing) || !(spacing == 0.0 || spacing >= 0.25)) {
    throw InputError("--keyframe-spacing", "must be 0 (off) or a distance of at least 0.25 m");
  }
  // Above 100 the search is greedy already; larger weights only overflow its costs.
  if (options.heuristic_weight && !(*options.heuristic_weight >= 1.0 && *options.heuristic_weight <= 100.0)) {
    throw InputError("--weight", "must be a number from 1 to 100");
  }
}

/// The map as a plan needs it: the grid, its clearance field and the planning maps of the footprint
/// grown by the margin and of the footprint itself (built only when asked for), from the map's cache
/// (flatnav map --cache) when one beside it is valid for this map and footprint.
class MapForPlanning {
 public:
  MapForPlanning(const std::string& path, const Robot& robot, double margin_m, std::ostream& err)
      : radius_m_(robot.footprint_radius_m()), grown_m_(radius_m_ + margin_m) {
    const std::string cache_path = io::map_cache_path(path);
    if (std::error_code ec; std::filesystem::exists(cache_path, ec)) {
      std::string why;
      cached_ = io::read_map_cache(cache_path, io::map_content_hash(path, robot.model(), {}), why);
      if (cached_ && !cached_->footprint(grown_m_)) cached_.reset(), why = "written for another footprint or margin";
      if (!cached_) err << "flatnav plan: not using the map cache " << cache_path << ": " << why << "\n";
      cache_status_ = cached_ ? "used" : "refused";
    }
    if (cached_) {
      grown_.emplace(take(grown_m_));
      if (grown_m_ != radius_m_ && cached_->footprint(radius_m_)) plain_.emplace(take(radius_m_));
    } else {
      grid_ = load_map(path, robot.model(), {});
      field_.emplace(grid_, true, setup_threads());
      grown_.emplace(*field_, grown_m_);
    }
  }

  [[nodiscard]] const OccupancyGrid& grid() const { return cached_ ? cached_->grid : grid_; }
  [[nodiscard]] const ClearanceField& field() const { return cached_ ? *cached_->field : *field_; }
  [[nodiscard]] const PlanningMap& grown() const { return *grown_; }
  /// The plain footprint's map (the grown one when no margin is asked).
  [[nodiscard]] const PlanningMap& plain() {
    if (grown_m_ == radius_m_) return *grown_;
    if (!plain_) plain_.emplace(field(), radius_m_);
    return *plain_;
  }
  /// "none" (no cache beside the map), "used", or "refused" (and why, on stderr).
  [[nodiscard]] const std::string& cache_status() const { return cache_status_; }

 private:
  PlanningMap take(double radius_m) {
    for (io::CachedFootprint& f : cached_->footprints)
      if (f.radius_m == radius_m) return PlanningMap(*cached_->field, radius_m, std::move(f.fine), std::move(f.coarse));
    return PlanningMap(*cached_->field, radius_m);
  }

  double radius_m_, grown_m_;
  std::optional<io::CachedMap> cached_;
  OccupancyGrid grid_;
  std::optional<ClearanceField> field_;
  std::optional<PlanningMap> grown_, plain_;
  std::string cache_status_ = "none";
};

}  // namespace

int run_plan(const PlanOptions& options, std::ostream& out, std::ostream& err) {
  std::vector<std::string> inputs = map_files(options.map_path);
  inputs.insert(inputs.end(), {options.robot_path, options.primitives_path});
  io::check_outputs({{"--out", options.out_path}, {"--svg", options.svg_path}}, inputs);
  check_planner_options(options);
  const Robot robot = load_robot(options.robot_path);
  const FlatConstants& k = robot.flat();
  const auto [sx, sy] = parse_pair(options.start, "--start");
  const auto [gx, gy] = parse_pair(options.goal, "--goal");
  PlanGoal goal{{gx, gy}, {0.0, 0.0}};
  if (!options.goal_velocity.empty()) {
    const auto [vx, vy] = parse_pair(options.goal_velocity, "--goal-velocity");
    if (std::hypot(vx, vy) > robot.limits().normal.speed_limit_mps)
      throw InputError("--goal-velocity", "is above the robot's speed limit");
    goal.velocity_mps = {vx, vy};
  }
  MapForPlanning prepared(options.map_path, robot, options.margin_m, err);
  const OccupancyGrid& grid = prepared.grid();
  const ClearanceField& field = prepared.field();
  require_plannable_extent(grid, LatticeConfig{}.resolution_m, "--map");
  require_on_map(grid, sx, sy, "--start");
  require_on_map(grid, gx, gy, "--goal");
  const PlanningMap& grown = prepared.grown();
  const auto plain = [&]() -> const PlanningMap& { return prepared.plain(); };
  PlanningProblem problem;
  problem.start = at_rest({sx, sy});
  problem.goal = goal;
  problem.limits = robot.limits();
  problem.termination.time_budget_ms = options.time_budget_ms;
  double setup_ms = 0.0;  // the planner's own, built before the query: not in its budget
  std::function<PlanResult(const PlanningMap&, const PlanningProblem&)> plan_on;
  std::optional<PrimitiveLibrary> library;
  PlannerOptions planner;
  if (options.planner == "lattice") {
    library = load_library(options.primitives_path, robot);
    // A weight asked for is kept throughout: no greedier search when it floods.
    if (options.heuristic_weight) planner.heuristic_weight = planner.flood_weight = *options.heuristic_weight;
    planner.anytime = options.anytime;
    planner.keyframe_spacing_m = options.keyframe_spacing_m;
    planner.record_reach = !options.svg_path.empty();
    plan_on = [&](const PlanningMap& map, const PlanningProblem& p) {
      const auto begin = std::chrono::steady_clock::now();
      LatticePlanner lattice(k, map, *library, LatticePlanner::OneQuery{});  // one query: pages as used
      setup_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
      return lattice.plan(p, planner);
    };
  } else {
    OmplPlanOptions ompl;
    ompl.source = *parse_ompl_source(options.planner.substr(5));
    ompl.record_reach = !options.svg_path.empty();
    ompl.keyframe_spacing_m = options.keyframe_spacing_m;
    plan_on = [&k, ompl](const PlanningMap& map, const PlanningProblem& p) { return plan_with_ompl(k, map, p, ompl); };
  }
  const MarginPlan answer = plan_keeping_margin(k, problem, options.margin_m, grown, plain, plan_on);
  const PlanResult& plan = answer.plan;
  io::JsonLine json;
  json.add("status", std::string(plan.status == PlanStatus::kOk ? "ok" : "no_path"))
      .add("planner", options.planner)
      .add("planning_time_ms", plan.planning_time_ms)
      .add("setup_ms", setup_ms)
      .add("map_cache", prepared.cache_status())
      .add("expansions", plan.expansions);
  if (plan.status != PlanStatus::kOk) {
    json.add("reason", std::string(to_string(plan.status)));
    out << json.str() << "\n";
    err << "flatnav plan: no path: " << to_string(plan.status) << "\n";
    return 1;
  }
  require_sample_count("--map", plan.chain.duration_s(), robot.control_period_s());
  // The samples go to the file as they are made (a long plan's are megabytes), measured on the way.
  double length = 0.0, max_lean = 0.0, max_speed = 0.0;
  std::optional<TrajectorySample> previous;
  const auto measure = [&](const TrajectorySample& s) {
    if (previous) length += std::hypot(s.x.x_m - previous->x.x_m, s.y.x_m - previous->y.x_m);
    max_lean = std::max(max_lean, std::hypot(s.x.lean_rad, s.y.lean_rad));
    max_speed = std::max(max_speed, std::hypot(s.x.v_mps, s.y.v_mps));
    previous = s;
  };
  const std::string svg = options.svg_path.empty()
                              ? ""
                              : io::plan_svg("flatnav plan on " + options.map_path,
                                             {&grid, &field, robot.footprint_radius_m(), k, robot.limits(), &plan.chain,
                                              &plan.keyframes_m, &plan.reach_m});
  io::OutputSet files;
  files.add(options.out_path, [&](std::FILE* f) {
    write_trajectory_csv(f, k, plan.chain, robot.control_period_s(), setup_threads(), measure);
  });
  if (!options.svg_path.empty()) files.add_text(options.svg_path, svg);
  files.commit();
  json.add("margin_m", answer.margin.margin_m)
      .add("margin_kept", answer.margin.kept)
      .add_array("tightest_point_m", {answer.margin.tightest_point_m[0], answer.margin.tightest_point_m[1]})
      .add("tightest_time_s", answer.margin.tightest_time_s)
      .add("duration_s", plan.chain.duration_s())
      .add("length_m", length)
      .add("max_lean_deg", max_lean * kDegPerRad)
      .add("max_speed_mps", max_speed)
      .add("min_clearance_m", plan.min_clearance_m)
      .add("smoothed", plan.smoothed)
      .add("source", std::string(to_string(plan.source)))
      .add("solutions", static_cast<long>(plan.solutions));
  out << json.str() << "\n";
  return 0;
}

}  // namespace flatnav::apps
