// flatnav_sim_node: the simulated ballbot (nonlinear plant, cascaded controller) on a ROS master.
// It follows /flatnav/trajectory with the lean command limit of /flatnav/feedforward, takes pushes on
// /flatnav/push, and publishes /odom, the odom -> base_link transform and the lean every control
// period. With /use_sim_time it drives /clock from its own time, rate_factor times real time;
// without, its stamps are the wall clock's (the time it started plus its own). In lockstep
// (~real_time false, the default under /use_sim_time) each step waits until the planner answered the
// last odometry; in real time (~real_time true, the default on the wall clock) it never waits.
#include <ros/ros.h>

#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Vector3.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/Float64MultiArray.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "flatnav/ros/bridge.hpp"
#include "flatnav/ros/laser.hpp"
#include "master_watch.hpp"
#include "ros_messages.hpp"

namespace {

using flatnav::ros_bridge::Sim;

class SimNode {
 public:
  SimNode(ros::NodeHandle& nh, std::unique_ptr<Sim> sim, double rate_factor, bool sim_time, bool real_time,
          std::string odom_frame, std::string base_frame)
      : sim_(std::move(sim)),
        rate_factor_(rate_factor),
        sim_time_(sim_time),
        odom_frame_(std::move(odom_frame)),
        base_frame_(std::move(base_frame)),
        lockstep_(!real_time),
        wall_start_(sim_time ? ros::Time(0.0) : ros::Time::now()) {
    odom_ = nh.advertise<nav_msgs::Odometry>("odom", 10);
    lean_ = nh.advertise<geometry_msgs::Vector3Stamped>("flatnav/lean", 10);
    if (sim_time_) clock_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
    trajectory_ = nh.subscribe("flatnav/trajectory", 1, &SimNode::on_trajectory, this);
    feedforward_ =
        nh.subscribe("flatnav/feedforward", 10, &SimNode::on_feedforward, this, ros::TransportHints().tcpNoDelay());
    push_ = nh.subscribe("flatnav/push", 10, &SimNode::on_push, this);
  }

  /// A simulated planar laser on `scan` (in the level `laser` frame at the ball, every kScanPeriod_s of the
  /// simulation's time) against the map on /map and the round obstacles of the sim's own world: `circles` to start
  /// with, replaced by each flatnav/sim_obstacles message (x, y, radius triples, m).
  void enable_laser(ros::NodeHandle& nh, std::vector<flatnav::ros_bridge::Circle> circles) {
    circles_ = std::move(circles);
    scan_ = nh.advertise<sensor_msgs::LaserScan>("scan", 2);
    map_ = nh.subscribe("map", 1, &SimNode::on_map, this);
    obstacles_ = nh.subscribe("flatnav/sim_obstacles", 2, &SimNode::on_obstacles, this);
    laser_ = true;
  }

  void run() {
    ros::WallRate rate(1.0 / (sim_->control_period_s() / rate_factor_));
    publish(true);  // the state at t = 0, before the first step
    while (ros::ok()) {
      ros::spinOnce();
      wait_for_answer();
      if (!sim_->step()) {
        ROS_ERROR_ONCE("flatnav_sim: the robot fell at t = %.3f s", sim_->time_s());
      }
      publish(true);
      if (laser_ && sim_->time_s() >= next_scan_s_) publish_scan(), next_scan_s_ = sim_->time_s() + kScanPeriod_s;
      rate.sleep();
    }
  }

 private:
  void on_trajectory(const std_msgs::Float64MultiArray::ConstPtr& msg) {
    std::vector<flatnav::ros_bridge::TrajectoryPoint> samples;
    long plan = 0;
    if (!flatnav::ros_msgs::trajectory_from_message(*msg, plan, samples)) {
      ROS_ERROR("flatnav_sim: a trajectory message that is not one (layout, order or values): ignored");
      return;
    }
    held_plan_ = std::max(held_plan_, plan);
    for (flatnav::ros_bridge::TrajectoryPoint& p : samples) p.t_s -= clock_offset_s();  // stamps to own time
    sim_->follow(std::move(samples));                                                   // none: hold where it is
  }

  /// In lockstep (simulated time), the step waits until the planner answered the last odometry, as
  /// a real robot's time would not run on while the planner plans: otherwise a plan made in 0.3 s of
  /// wall time would start rate_factor x 0.3 s in the past. Without a planner there is no waiting.
  void wait_for_answer() {
    if (!lockstep_ || feedforward_.getNumPublishers() == 0) return;
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(kLockstepTimeout_s);
    ros::WallTime resend = ros::WallTime::now() + ros::WallDuration(kResend_s);
    // Answered, and the plan the answer belongs to is here (the trajectory comes on its own connection).
    while (ros::ok() && (answered_s_ + 1e-9 < sim_->time_s() || held_plan_ < wanted_plan_) &&
           ros::WallTime::now() < give_up) {
      ros::WallDuration(5e-5).sleep();
      ros::spinOnce();
      // A message sent before the planner connected is lost: the same state again, until answered.
      // The transform is not sent again: tf takes a second one at the same stamp for an error.
      if (ros::WallTime::now() > resend) publish(false), resend = ros::WallTime::now() + ros::WallDuration(kResend_s);
    }
  }

  void on_feedforward(const std_msgs::Float64MultiArray::ConstPtr& msg) {
    if (msg->data.size() != flatnav::ros_msgs::kFeedforwardWidth) return;
    if (std::isfinite(msg->data[0])) answered_s_ = std::max(answered_s_, msg->data[0] - clock_offset_s());
    if (std::isfinite(msg->data[10])) wanted_plan_ = std::max(wanted_plan_, static_cast<long>(msg->data[10]));
    const double limit = msg->data[7];
    const bool stopping = msg->data[8] > 0.5;
    if (msg->data[9] < 0.5 || !std::isfinite(limit) || limit <= 0.0) return;
    if (limit != lean_limit_rad_ || stopping != stopping_) {
      lean_limit_rad_ = limit, stopping_ = stopping;
      sim_->follow_limits(lean_limit_rad_, stopping_);
    }
  }

  void on_map(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
    if (!flatnav::ros_msgs::grid_from_message(*msg, world_))
      ROS_ERROR("flatnav_sim: a rotated map: the laser ignores it");
  }

  void on_obstacles(const std_msgs::Float64MultiArray::ConstPtr& msg) {
    if (msg->data.size() % 3 != 0) {
      ROS_ERROR("flatnav_sim: flatnav/sim_obstacles needs x, y, radius triples: ignored");
      return;
    }
    circles_.clear();
    for (std::size_t i = 0; i < msg->data.size(); i += 3)
      circles_.push_back({msg->data[i], msg->data[i + 1], msg->data[i + 2]});
    ROS_WARN("flatnav_sim: %zu obstacle(s) in the world", circles_.size());
  }

  void publish_scan() {
    const flatnav::ros_bridge::PlanarStateData s = sim_->state();
    flatnav::ros_bridge::ScanGeometry geometry{-M_PI, 2.0 * M_PI / kBeams, 0.05, kRangeMax_m};
    sensor_msgs::LaserScan scan;
    scan.header.frame_id = laser_frame_;
    scan.header.stamp = stamp();
    // The simulated laser does not lean with the body: its frame is the ball's place, level, no yaw.
    geometry_msgs::TransformStamped tf;
    tf.header.frame_id = odom_frame_;
    tf.header.stamp = scan.header.stamp;
    tf.child_frame_id = laser_frame_;
    tf.transform.translation.x = s.x_m, tf.transform.translation.y = s.y_m;
    tf.transform.rotation.w = 1.0;
    broadcaster_.sendTransform(tf);
    scan.angle_min = static_cast<float>(geometry.angle_min_rad);
    scan.angle_increment = static_cast<float>(geometry.increment_rad);
    scan.angle_max = static_cast<float>(geometry.angle_min_rad + (kBeams - 1) * geometry.increment_rad);
    scan.scan_time = static_cast<float>(kScanPeriod_s);
    scan.range_min = static_cast<float>(geometry.range_min_m);
    scan.range_max = static_cast<float>(geometry.range_max_m);
    scan.ranges = flatnav::ros_bridge::simulate_scan(world_, circles_, s.x_m, s.y_m, geometry, kBeams);
    scan_.publish(scan);
  }

  void on_push(const geometry_msgs::Vector3::ConstPtr& msg) {
    if (!std::isfinite(msg->x) || !std::isfinite(msg->y)) {
      ROS_ERROR("flatnav_sim: a push that is not finite: ignored");
      return;
    }
    ROS_INFO("flatnav_sim: pushed by (%.3f, %.3f) m/s at t = %.3f s", msg->x, msg->y, sim_->time_s());
    sim_->push(msg->x, msg->y);
  }

  /// The simulation's time now as a stamp: itself on simulated time, the start plus it on the wall clock.
  [[nodiscard]] ros::Time stamp() const { return wall_start_ + ros::Duration(sim_->time_s()); }
  /// The stamps' time less the simulation's own: 0 on simulated time, the start on the wall clock.
  [[nodiscard]] double clock_offset_s() const { return wall_start_.toSec(); }

  void publish(bool with_transform) {
    const ros::Time now = stamp();
    if (sim_time_) {
      rosgraph_msgs::Clock c;
      c.clock = now;
      clock_.publish(c);
    }
    const flatnav::ros_bridge::PlanarStateData s = sim_->state();
    nav_msgs::Odometry odom = flatnav::ros_msgs::odometry_message(s, odom_frame_, base_frame_);
    odom.header.stamp = now;
    odom_.publish(odom);
    geometry_msgs::TransformStamped tf;
    tf.header = odom.header;
    tf.child_frame_id = base_frame_;
    tf.transform.translation.x = s.x_m, tf.transform.translation.y = s.y_m;
    tf.transform.rotation = odom.pose.pose.orientation;
    if (with_transform) broadcaster_.sendTransform(tf);
    geometry_msgs::Vector3Stamped lean;
    lean.header = odom.header;
    lean.vector.x = s.lean_x_rad, lean.vector.y = s.lean_y_rad;
    lean_.publish(lean);
  }

  std::unique_ptr<Sim> sim_;
  double rate_factor_;
  bool sim_time_;
  std::string odom_frame_, base_frame_;
  static constexpr double kLockstepTimeout_s = 2.0;  // then the planner is taken to be gone
  static constexpr double kResend_s = 0.02;
  bool lockstep_ = true;
  double answered_s_ = -1.0;              // the latest odometry time the planner answered
  long wanted_plan_ = 0, held_plan_ = 0;  // the plan number the answers name, and the latest one received
  ros::Time wall_start_;                  // without simulated time, stamps are this plus the simulation's time
  double lean_limit_rad_ = 0.0;
  bool stopping_ = false;
  ros::Publisher odom_, lean_, clock_, scan_;
  ros::Subscriber trajectory_, feedforward_, push_, map_, obstacles_;
  static constexpr int kBeams = 360;
  static constexpr double kScanPeriod_s = 0.1, kRangeMax_m = 8.0;
  bool laser_ = false;
  std::string laser_frame_ = "laser";
  double next_scan_s_ = 0.0;
  flatnav::ros_bridge::GridData world_;  // the map the laser sees, with the circles
  std::vector<flatnav::ros_bridge::Circle> circles_;
  tf2_ros::TransformBroadcaster broadcaster_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "flatnav_sim");
  ros::NodeHandle nh, pnh("~");
  std::string robot, odom_frame, base_frame;
  double x = 0.0, y = 0.0, rate_factor = 1.0;
  bool sim_time = false, real_time = false;
  pnh.param<std::string>("robot", robot, "");
  pnh.param("start_x", x, 0.0);
  pnh.param("start_y", y, 0.0);
  pnh.param("rate_factor", rate_factor, 1.0);
  std::string map_frame;
  pnh.param<std::string>("odom_frame", odom_frame, "odom");
  pnh.param<std::string>("map_frame", map_frame, "map");
  pnh.param<std::string>("base_frame", base_frame, "base_link");
  nh.param("/use_sim_time", sim_time, false);
  // ~real_time: true, false, or "auto" (or unset): real time on the wall clock, lockstep on simulated time.
  real_time = !sim_time;
  if (!pnh.getParam("real_time", real_time)) {
    std::string mode = "auto";
    pnh.getParam("real_time", mode);
    if (mode == "true" || mode == "false")
      real_time = mode == "true";
    else if (mode != "auto") {
      ROS_FATAL("flatnav_sim: ~real_time must be true, false or auto, not '%s'", mode.c_str());
      return 2;
    }
  }
  if (real_time && !sim_time && rate_factor != 1.0) {
    ROS_FATAL("flatnav_sim: on the wall clock (no /use_sim_time) the simulation runs at real time: rate_factor 1");
    return 2;
  }
  if (!std::isfinite(rate_factor) || rate_factor <= 0.0) {
    ROS_FATAL("flatnav_sim: rate_factor must be a positive number");
    return 2;
  }
  std::unique_ptr<Sim> sim;
  try {
    sim = std::make_unique<Sim>(robot, x, y);
  } catch (const std::exception& e) {
    ROS_FATAL("flatnav_sim: %s", e.what());
    return 2;
  }
  // The simulated odometry does not drift: map -> odom is the identity, sent once (latched).
  tf2_ros::StaticTransformBroadcaster static_broadcaster;
  if (!map_frame.empty() && map_frame != odom_frame) {
    geometry_msgs::TransformStamped identity;
    identity.header.frame_id = map_frame;
    identity.child_frame_id = odom_frame;
    identity.transform.rotation.w = 1.0;
    static_broadcaster.sendTransform(identity);
  }
  SimNode node(nh, std::move(sim), rate_factor, sim_time, real_time, odom_frame, base_frame);
  bool laser = false;
  pnh.param("laser", laser, false);
  if (laser) {
    std::vector<double> flat;  // ~obstacles: x, y, radius triples
    pnh.param("obstacles", flat, std::vector<double>{});
    if (flat.size() % 3 != 0) {
      ROS_FATAL("flatnav_sim: ~obstacles needs x, y, radius triples");
      return 2;
    }
    std::vector<flatnav::ros_bridge::Circle> circles;
    for (std::size_t i = 0; i < flat.size(); i += 3) circles.push_back({flat[i], flat[i + 1], flat[i + 2]});
    node.enable_laser(nh, std::move(circles));
  }
  ROS_INFO("flatnav_sim: %s, %s", sim_time ? "on simulated time (/clock)" : "on the wall clock",
           real_time ? "in real time" : "in lockstep with the planner");
  const flatnav::ros_nodes::MasterWatch master;
  node.run();
  return master.exit_code();
}
