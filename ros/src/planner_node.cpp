// flatnav_planner_node: the navigation of `flatnav run` on a ROS master (C++17: ROS 1's headers).
// Every /odom message is one control step: the Navigator answers it (the reference, and on a push
// a rejoin or a map-checked stop, then a plan from the moving stop), and the node publishes what
// changed. The step never waits: searches run on the navigator's worker thread (a goal or a map
// only asks for one), and a new plan's Path and trajectory are sampled and published on the node's
// publishing thread, so that a long plan's thousands of samples never hold up a control step.
#include <ros/ros.h>

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/String.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "flatnav/ros/bridge.hpp"
#include "master_watch.hpp"
#include "ros_messages.hpp"

namespace {

using flatnav::ros_bridge::ControlStep;
using flatnav::ros_bridge::PlanarStateData;
using flatnav::ros_bridge::PlanCopy;
using flatnav::ros_bridge::Planner;

/// The control step's wall time over the whole run, in 1 us bins up to 50 ms (fixed memory, however
/// long the run: the percentiles are exact to a microsecond).
struct StepTimes {
  static constexpr int kBins = 50000;
  std::vector<long> counts = std::vector<long>(kBins + 1, 0);
  long calls = 0;
  double max_ms = 0.0;
  void add(double ms) {
    ++calls, max_ms = std::max(max_ms, ms);
    ++counts[static_cast<std::size_t>(std::min<double>(kBins, std::max(0.0, ms * 1000.0)))];
  }
  [[nodiscard]] double percentile_ms(double q) const {
    long seen = 0;
    for (int i = 0; i <= kBins; ++i)
      if ((seen += counts[i]) >= q * calls) return (i + 1) / 1000.0;
    return max_ms;
  }
};

/// At most one log line a second by the wall clock. roscpp's ROS_*_THROTTLE runs on ros::Time, which
/// under /use_sim_time starts at 0: it swallowed every line of the first simulated second.
class WallThrottle {
 public:
  [[nodiscard]] bool ready() {
    const auto now = std::chrono::steady_clock::now();
    if (now < next_) return false;
    next_ = now + std::chrono::seconds(1);
    return true;
  }

 private:
  std::chrono::steady_clock::time_point next_{};
};

std::string status_json(const std::string& event, double ms) {
  char timing[64] = "";
  if (ms >= 0.0) std::snprintf(timing, sizeof timing, ", \"planning_ms\": %.3f", ms);
  return "{\"event\": \"" + flatnav::ros_msgs::json_escaped(event) + "\"" + timing + "}";
}

/// The Path and the trajectory of each new plan, sampled and published on a thread of its own, in the
/// order the plans came, each followed by the status line that reports it.
class PlanPublisher {
 public:
  PlanPublisher(ros::Publisher path, ros::Publisher trajectory, ros::Publisher status, std::string frame,
                double period_s, double lean_limit_rad)
      : path_(std::move(path)),
        trajectory_(std::move(trajectory)),
        status_(std::move(status)),
        frame_(std::move(frame)),
        period_s_(period_s),
        lean_limit_rad_(lean_limit_rad),
        thread_([this] { run(); }) {}
  ~PlanPublisher() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_one();
    thread_.join();
  }
  PlanPublisher(const PlanPublisher&) = delete;
  PlanPublisher& operator=(const PlanPublisher&) = delete;

  /// Queues plan `number` (empty: hold where you are) and the status line to publish after it.
  void publish(PlanCopy plan, long number, std::string status) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      queue_.push_back({std::move(plan), number, std::move(status)});
    }
    wake_.notify_one();
  }

 private:
  struct Item {
    PlanCopy plan;
    long number = 0;
    std::string status;
  };

  void run() {
    const sched_param normal{};  // sampling and sending at the normal priority, whatever the node's
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
    for (;;) {
      Item item;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || !queue_.empty(); });
        if (queue_.empty()) return;  // stopped, and everything queued was sent
        item = std::move(queue_.front());
        queue_.pop_front();
      }
      // The Path first, from a tenth of a second's sampling: a viewer has it before the control-rate
      // trajectory (about 500 samples a second) is sampled and sent.
      path_.publish(flatnav::ros_msgs::path_message(item.plan.sample(kPathPeriod_s), frame_));
      trajectory_.publish(
          flatnav::ros_msgs::trajectory_message(item.plan.sample(period_s_), lean_limit_rad_, item.number));
      std_msgs::String s;
      s.data = item.status;
      status_.publish(s);
    }
  }

  static constexpr double kPathPeriod_s = 0.1;
  ros::Publisher path_, trajectory_, status_;
  std::string frame_;
  double period_s_, lean_limit_rad_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Item> queue_;
  bool stop_ = false;
  std::thread thread_;  // last: started once everything above is constructed
};

class PlannerNode {
 public:
  PlannerNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, std::unique_ptr<Planner> planner, std::string frame)
      : planner_(std::move(planner)), frame_(std::move(frame)) {
    path_ = nh.advertise<nav_msgs::Path>("flatnav/plan", 1, true);
    trajectory_ = nh.advertise<std_msgs::Float64MultiArray>("flatnav/trajectory", 1, true);
    feedforward_ = nh.advertise<std_msgs::Float64MultiArray>("flatnav/feedforward", 10);
    status_ = nh.advertise<std_msgs::String>("flatnav/status", 10, true);
    step_times_ = nh.advertise<std_msgs::String>("flatnav/step_times", 1);
    publisher_ = std::make_unique<PlanPublisher>(path_, trajectory_, status_, frame_, planner_->control_period_s(),
                                                 planner_->lean_limit_rad());
    map_ = nh.subscribe("map", 1, &PlannerNode::on_map, this);
    goal_ = nh.subscribe("move_base_simple/goal", 1, &PlannerNode::on_goal, this);
    odom_ = nh.subscribe("odom", 10, &PlannerNode::on_odom, this, ros::TransportHints().tcpNoDelay());
    report_ = pnh.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { report_step_times(); });
  }

 private:
  void on_map(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
    if (!frame_ok(msg->header.frame_id, "map")) return;
    flatnav::ros_bridge::GridData grid;
    const bool had_plan = planner_->has_plan();
    const std::string why = flatnav::ros_msgs::grid_from_message(*msg, grid)
                                ? planner_->set_map(grid, measured_, t_s_)
                                : std::string("the map is rotated (its origin's orientation is not the identity)");
    if (!why.empty()) {
      ROS_ERROR("flatnav_planner: map rejected: %s", why.c_str());
      publish_status("map rejected: " + why);
      return;
    }
    ROS_INFO("flatnav_planner: map %d x %d at %.3f m", msg->info.width, msg->info.height, msg->info.resolution);
    publish_status("map ok");
    if (had_plan && !planner_->has_plan()) {
      ROS_ERROR("flatnav_planner: the goal has no plan on the new map");
      publish_hold("new map: no plan for the goal: holding");
    }
  }

  void on_goal(const geometry_msgs::PoseStamped::ConstPtr& msg) {
    if (!frame_ok(msg->header.frame_id, "goal")) return;
    if (!have_odom_) {
      ROS_ERROR("flatnav_planner: goal ignored: no odometry yet");
      publish_status("goal ignored: no odometry yet");
      return;
    }
    const bool had_plan = planner_->has_plan();
    const std::string why = planner_->set_goal(msg->pose.position.x, msg->pose.position.y, measured_, t_s_);
    if (!why.empty()) {
      ROS_ERROR("flatnav_planner: goal (%g, %g) rejected: %s", msg->pose.position.x, msg->pose.position.y, why.c_str());
      publish_status("goal rejected: " + why);
      if (had_plan && !planner_->has_plan()) publish_hold("no plan: holding");
      return;
    }
    ROS_INFO("flatnav_planner: planning to (%g, %g)", msg->pose.position.x, msg->pose.position.y);
    publish_status("planning");
  }

  // The control step.
  void on_odom(const nav_msgs::Odometry::ConstPtr& msg) {
    const auto begin = std::chrono::steady_clock::now();
    PlanarStateData m = flatnav::ros_msgs::state_from_odometry(*msg);
    const std::string& frame = msg->header.frame_id;
    if (!frame.empty() && frame != frame_ && flatnav::ros_bridge::finite(m) &&
        !to_planning_frame(frame, msg->header.stamp, m)) {
      if (untransformed_log_.ready())
        ROS_ERROR("flatnav_planner: odometry in frame '%s' ignored: no transform to '%s'", frame.c_str(),
                  frame_.c_str());
      if (untransformed_frames_.insert(frame).second)
        publish_status("odometry ignored: no transform from '" + frame + "' to '" + frame_ + "'");
      answer_refused(msg->header.stamp.toSec());
      return;
    }
    if (!flatnav::ros_bridge::finite(m)) {
      if (bad_odometry_log_.ready())
        ROS_ERROR("flatnav_planner: odometry with a value that is not finite (or not a unit quaternion): ignored");
      if (!bad_odometry_reported_) publish_status("odometry ignored: a value is not finite");
      bad_odometry_reported_ = true;
      answer_refused(msg->header.stamp.toSec());
      return;
    }
    if (!have_odom_) publish_status("odometry ok");
    measured_ = m, t_s_ = msg->header.stamp.toSec(), have_odom_ = true;
    const auto stepped = std::chrono::steady_clock::now();
    ControlStep step = planner_->step(t_s_, m);
    navigator_times_ms_.add(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - stepped).count());
    if (step.new_plan) {
      publish_plan(std::move(step.plan), step.event, step.event_ms);
    } else if (step.dropped_plan) {
      ROS_ERROR("flatnav_planner: %s", step.event.c_str());
      publish_status("goal rejected: " + step.event);
      publish_hold("no plan: holding");
    } else if (!step.event.empty()) {
      publish_status(step.event, step.event_ms);
    }
    feedforward_.publish(flatnav::ros_msgs::feedforward_message(step, t_s_, step.tracking ? plan_number_ : 0));
    if (step.arrived && !arrived_) publish_status("arrived");
    arrived_ = step.arrived;
    step_times_ms_.add(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count());
  }

  /// Refused odometry is answered all the same (not tracking), so that a simulation in lockstep does
  /// not wait on it.
  void answer_refused(double t_s) {
    feedforward_.publish(flatnav::ros_msgs::feedforward_message(ControlStep{}, t_s, 0));
  }

  /// The state brought from `frame` into the planning frame through tf: at its stamp, or the latest
  /// transform (a static one has no time); false when tf has none.
  bool to_planning_frame(const std::string& frame, const ros::Time& stamp, PlanarStateData& m) {
    geometry_msgs::TransformStamped t;
    try {
      t = tf_.canTransform(frame_, frame, stamp) ? tf_.lookupTransform(frame_, frame, stamp)
                                                 : tf_.lookupTransform(frame_, frame, ros::Time(0));
    } catch (const tf2::TransformException&) {
      return false;
    }
    const geometry_msgs::Quaternion& q = t.transform.rotation;
    m = flatnav::ros_bridge::in_parent_frame(m, t.transform.translation.x, t.transform.translation.y,
                                             flatnav::ros_bridge::yaw_of_quaternion(q.w, q.x, q.y, q.z));
    return true;
  }

  bool frame_ok(const std::string& frame, const char* what) {
    if (frame.empty() || frame == frame_) return true;
    ROS_ERROR("flatnav_planner: %s in frame '%s' ignored: this node plans in '%s'", what, frame.c_str(),
              frame_.c_str());
    publish_status(std::string(what) + " ignored: frame '" + frame + "' is not '" + frame_ + "'");
    return false;
  }

  /// A new plan: its Path and trajectory go out on the publishing thread, then the status line.
  void publish_plan(PlanCopy plan, const std::string& event, double ms) {
    ++plan_number_;
    publisher_->publish(std::move(plan), plan_number_, status_json(event, ms));
    if (event.rfind("plan ok", 0) == 0) ROS_INFO("flatnav_planner: %s in %.1f ms", event.c_str(), ms);
  }

  // The plan was dropped (a new goal or map without one): an empty Path and trajectory, hold.
  void publish_hold(const std::string& event) {
    ++plan_number_;
    publisher_->publish(PlanCopy{}, plan_number_, status_json(event, -1.0));
  }

  void publish_status(const std::string& event, double ms = -1.0) {
    std_msgs::String s;
    s.data = status_json(event, ms);
    status_.publish(s);
  }

  void report_step_times() {
    const StepTimes& t = step_times_ms_;
    if (t.calls == 0) return;
    const double p50 = t.percentile_ms(0.5), p99 = t.percentile_ms(0.99), p999 = t.percentile_ms(0.999);
    ROS_INFO("flatnav_planner: control step %ld calls, median %.3f ms, p99 %.3f ms, p99.9 %.3f ms, max %.3f ms",
             t.calls, p50, p99, p999, t.max_ms);
    const StepTimes& n = navigator_times_ms_;
    char text[320];
    std::snprintf(text, sizeof text,
                  "{\"calls\": %ld, \"p50_ms\": %.4f, \"p99_ms\": %.4f, \"p999_ms\": %.4f, \"max_ms\": %.4f, "
                  "\"navigator_p999_ms\": %.4f, \"navigator_max_ms\": %.4f}",
                  t.calls, p50, p99, p999, t.max_ms, n.calls ? n.percentile_ms(0.999) : 0.0, n.max_ms);
    std_msgs::String s;
    s.data = text;
    step_times_.publish(s);
  }

  std::unique_ptr<Planner> planner_;
  std::string frame_;
  ros::Publisher path_, trajectory_, feedforward_, status_, step_times_;
  ros::Subscriber map_, goal_, odom_;
  ros::WallTimer report_;
  PlanarStateData measured_;
  double t_s_ = 0.0;
  bool have_odom_ = false, arrived_ = false, bad_odometry_reported_ = false;
  std::set<std::string> untransformed_frames_;  // reported once each (tf may also lag at start-up)
  WallThrottle untransformed_log_, bad_odometry_log_;
  tf2_ros::Buffer tf_;
  tf2_ros::TransformListener tf_listener_{tf_};
  long plan_number_ = 0;  // of the latest trajectory sent
  StepTimes step_times_ms_;
  StepTimes navigator_times_ms_;              // the navigator's own share of each step (the rest is ROS: tf, messages)
  std::unique_ptr<PlanPublisher> publisher_;  // last: stopped (its queue sent) first
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "flatnav_planner");
  ros::NodeHandle nh, pnh("~");
  flatnav::ros_bridge::PlannerConfig config;
  pnh.param<std::string>("robot", config.robot_yaml, "");
  pnh.param<std::string>("primitives", config.primitives_yaml, "");
  pnh.param("time_budget_ms", config.time_budget_ms, config.time_budget_ms);
  pnh.param("tracking_margin_m", config.tracking_margin_m, config.tracking_margin_m);
  pnh.param("search_horizon_s", config.search_horizon_s, config.search_horizon_s);
  std::string frame;
  pnh.param<std::string>("frame_id", frame, "map");
  std::unique_ptr<Planner> planner;
  try {
    planner = std::make_unique<Planner>(config);
  } catch (const std::exception& e) {
    ROS_FATAL("flatnav_planner: %s", e.what());
    return 2;
  }
  int realtime_priority = 0;
  pnh.param("realtime_priority", realtime_priority, 0);
  PlannerNode node(nh, pnh, std::move(planner), frame);
  if (realtime_priority > 0) {
    // The callbacks (the control step) run on this thread: on SCHED_FIFO nothing of normal priority
    // preempts a step. The threads the node starts (searches, publishing) set themselves back to normal.
    const sched_param param{realtime_priority};
    const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (error != 0)
      ROS_ERROR("flatnav_planner: realtime_priority %d refused: %s", realtime_priority, std::strerror(error));
    else
      ROS_INFO("flatnav_planner: control step on SCHED_FIFO at priority %d", realtime_priority);
  }
  const flatnav::ros_nodes::MasterWatch master;
  ros::spin();
  return master.exit_code();
}
