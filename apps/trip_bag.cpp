#include "trip_bag.hpp"

#include <iterator>
#include <optional>

#include "flatnav/io/rosbag.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"
#include "json_line.hpp"

namespace flatnav::apps {
namespace {

constexpr const char* kMapFrame = "map";
constexpr const char* kBaseFrame = "base_link";
constexpr double kPathPeriod_s = 0.1;  // as the planner node samples its Path
enum Topic { kMap, kPlan, kOdom, kLean, kPush, kStatus };

/// As the planner node sends it: the planning time only with a plan.
std::vector<std::uint8_t> status_message(const std::string& event, std::optional<double> planning_ms) {
  JsonLine json;
  json.add("event", event);
  if (planning_ms) json.add("planning_ms", *planning_ms);
  return io::RosMessage().str(json.str()).take();
}

}  // namespace

std::string trip_bag(const NavigationWorld& world, const TripResult& trip, const std::vector<Push>& pushes,
                     double start_wall_s) {
  using io::RosTime;
  const auto stamp = [&](double t_s) { return RosTime::from_seconds(start_wall_s + t_s); };
  io::BagWriter bag;
  const io::RosMessageType* types[] = {&io::ros_types::kOccupancyGrid, &io::ros_types::kPath,
                                       &io::ros_types::kOdometry,      &io::ros_types::kVector3Stamped,
                                       &io::ros_types::kVector3,       &io::ros_types::kString};
  static_assert(std::size(types) == std::size(kBagTopics));
  for (int i = 0; i < int(std::size(types)); ++i)
    bag.add_topic(kBagTopics[i], *types[i], i == kMap || i == kPlan || i == kStatus);

  const FlatConstants& k = world.constants();
  bag.add_message(kMap, stamp(0.0), io::occupancy_grid_message(world.grid(), kMapFrame, stamp(0.0)));
  std::uint32_t plans = 0;
  const auto add_plan = [&](double t_s, const Chain& plan, const std::string& event, double ms) {
    bag.add_message(kPlan, stamp(t_s),
                    io::path_message(sample_trajectory(k, plan, kPathPeriod_s), kMapFrame, start_wall_s, plans++));
    bag.add_message(kStatus, stamp(t_s), status_message(event, ms));
  };
  add_plan(0.0, trip.first_plan, "plan ok", trip.first_plan_ms);
  for (std::size_t i = 0; i < trip.replans.size(); ++i) {
    const Replan& r = trip.replans[i];
    const bool ok = r.status == PlanStatus::kOk;
    const std::string event = std::string(to_string(r.kind)) + " " + (ok ? "ok" : to_string(r.status));
    if (ok)
      add_plan(r.t_s, trip.replan_plans[i], event, r.time_ms);
    else
      bag.add_message(kStatus, stamp(r.t_s), status_message(event, std::nullopt));
  }
  std::uint32_t seq = 0;
  for (const LogRow& row : trip.simulation.log) {
    const RosTime t = stamp(row.t_s);
    bag.add_message(kOdom, t, io::odometry_message(row.x, row.y, kMapFrame, kBaseFrame, t, seq));
    bag.add_message(
        kLean, t, io::RosMessage().header(seq, t, kBaseFrame).f64(row.x.lean_rad).f64(row.y.lean_rad).f64(0.0).take());
    ++seq;
  }
  for (const Push& p : pushes) {
    if (p.t_s > trip.duration_s) continue;  // the trip ended first
    bag.add_message(kPush, stamp(p.t_s), io::RosMessage().f64(p.vx_mps).f64(p.vy_mps).f64(0.0).take());
  }
  return bag.file_bytes();
}

}  // namespace flatnav::apps
