#include "flatnav/io/trip_bag.hpp"

#include <iterator>
#include <optional>

#include "flatnav/io/json_line.hpp"
#include "flatnav/io/rosbag.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav::io {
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
  return RosMessage().str(json.str()).take();
}

}  // namespace

std::string trip_bag(const TripRecord& trip, double start_wall_s) {
  const auto stamp = [&](double t_s) { return RosTime::from_seconds(start_wall_s + t_s); };
  BagWriter bag;
  const RosMessageType* types[] = {&ros_types::kOccupancyGrid,  &ros_types::kPath,    &ros_types::kOdometry,
                                   &ros_types::kVector3Stamped, &ros_types::kVector3, &ros_types::kString};
  static_assert(std::size(types) == std::size(kBagTopics));
  for (int i = 0; i < int(std::size(types)); ++i)
    bag.add_topic(kBagTopics[i], *types[i], i == kMap || i == kPlan || i == kStatus);

  bag.add_message(kMap, stamp(0.0), occupancy_grid_message(*trip.grid, kMapFrame, stamp(0.0)));
  std::uint32_t plans = 0;
  for (const TripEvent& e : trip.events) {
    if (e.plan) {
      bag.add_message(
          kPlan, stamp(e.t_s),
          path_message(sample_trajectory(trip.constants, *e.plan, kPathPeriod_s), kMapFrame, start_wall_s, plans++));
      bag.add_message(kStatus, stamp(e.t_s), status_message(e.event, e.planning_ms));
    } else {
      bag.add_message(kStatus, stamp(e.t_s), status_message(e.event, std::nullopt));
    }
  }
  std::uint32_t seq = 0;
  for (const LogRow& row : *trip.log) {
    const RosTime t = stamp(row.t_s);
    bag.add_message(kOdom, t, odometry_message(row.x, row.y, kMapFrame, kBaseFrame, t, seq));
    bag.add_message(kLean, t,
                    RosMessage().header(seq, t, kBaseFrame).f64(row.x.lean_rad).f64(row.y.lean_rad).f64(0.0).take());
    ++seq;
  }
  for (const Push& p : trip.pushes) {
    if (p.t_s > trip.duration_s) continue;  // the trip ended first
    bag.add_message(kPush, stamp(p.t_s), RosMessage().f64(p.vx_mps).f64(p.vy_mps).f64(0.0).take());
  }
  return bag.file_bytes();
}

}  // namespace flatnav::io
