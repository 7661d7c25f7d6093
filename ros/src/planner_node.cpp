// flatnav_planner_node: the navigation of `flatnav run` on a ROS master (C++17: ROS 1's headers).
// Every /odom message is one control step: the Navigator answers it (the reference, and on a push
// a rejoin or a map-checked stop, then a plan from the moving stop), and the node publishes what
// changed: the command (flatnav/command, cmd_vel, flatnav/feedforward). The step never waits:
// odometry is served by ros::spin on the main thread alone; maps, goals (move_base_simple/goal and
// the move_base action), diagnostics and action outcomes by a second spinner on a queue of their
// own, so that a new map's clearance field is built without holding up a step; searches run on the
// navigator's worker thread, and a new plan's Path and trajectories are sampled and published on
// the node's publishing thread. One mutex guards the planner; only short work is done under it.
#include <ros/ros.h>

#include <actionlib/server/action_server.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/callback_queue.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/String.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>

#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <semaphore.h>
#include <sys/mman.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "flatnav/nav/detail/pi_mutex.hpp"
#include "flatnav/ros/bridge.hpp"
#include "flatnav/ros/laser.hpp"
#include "master_watch.hpp"
#include "ros_messages.hpp"
#include "serialized_message.hpp"

namespace {

using flatnav::ros_bridge::ControlStep;
using flatnav::ros_bridge::PlanarStateData;
using flatnav::ros_bridge::PlanCopy;
using flatnav::ros_bridge::Planner;

/// The control step's wall time over the whole run, in 1 us bins up to 50 ms (fixed memory, however
/// long the run: the percentiles are exact to a microsecond).
struct StepTimes {
  static constexpr int kBins = 50000;
  static constexpr int kPerCoarse = 100;  // a coarse bin holds 100 fine ones (0.1 ms)
  std::vector<long> counts = std::vector<long>(kBins + 1, 0);
  std::vector<long> coarse = std::vector<long>(kBins / kPerCoarse + 1, 0);
  long calls = 0;
  double max_ms = 0.0;
  void add(double ms) {
    ++calls, max_ms = std::max(max_ms, ms);
    const auto bin = static_cast<std::size_t>(std::min<double>(kBins, std::max(0.0, ms * 1000.0)));
    ++counts[bin], ++coarse[bin / kPerCoarse];
  }
  /// Through the coarse bins first, then the fine ones of one: a few hundred additions, so that the
  /// report holds the node's lock for microseconds.
  [[nodiscard]] double percentile_ms(double q) const {
    long seen = 0;
    for (std::size_t c = 0; c < coarse.size(); ++c) {
      if (seen + coarse[c] < q * calls) {
        seen += coarse[c];
        continue;
      }
      for (std::size_t i = c * kPerCoarse; i < std::min(counts.size(), (c + 1) * kPerCoarse); ++i)
        if ((seen += counts[i]) >= q * calls) return static_cast<double>(i + 1) / 1000.0;
    }
    return max_ms;
  }
};

/// At most one log line a period (default a second) by the wall clock. roscpp's ROS_*_THROTTLE runs on ros::Time, which
/// under /use_sim_time starts at 0: it swallowed every line of the first simulated second.
class WallThrottle {
 public:
  explicit WallThrottle(std::chrono::steady_clock::duration period = std::chrono::seconds(1)) : period_(period) {}
  [[nodiscard]] bool ready() {
    const auto now = std::chrono::steady_clock::now();
    if (now < next_) return false;
    next_ = now + period_;
    return true;
  }

 private:
  std::chrono::steady_clock::duration period_;
  std::chrono::steady_clock::time_point next_{};
};

/// printf into a string (for log lines, which the plan publisher's thread writes out).
template <class... Args>
std::string printed(const char* format, Args... args) {
  const int length = std::snprintf(nullptr, 0, format, args...);
  std::string out(static_cast<std::size_t>(std::max(0, length)), '\0');
  std::snprintf(out.data(), out.size() + 1, format, args...);
  return out;
}

std::string status_json(const std::string& event, double ms) {
  char timing[64] = "";
  if (ms >= 0.0) std::snprintf(timing, sizeof timing, ", \"planning_ms\": %.3f", ms);
  return "{\"event\": \"" + flatnav::ros_msgs::json_escaped(event) + "\"" + timing + "}";
}

using flatnav::detail::PiMutex;  // the node's lock: a control step on SCHED_FIFO waits for it

/// A wake-up for a thread that waits for work (a POSIX semaphore, one post per piece of work or
/// stop). Posting takes no lock: a control step that queues work never waits for the thread it wakes,
/// as a condition variable's notify may (for the mutex inside it).
class Wakeup {
 public:
  Wakeup() { sem_init(&semaphore_, 0, 0); }
  ~Wakeup() { sem_destroy(&semaphore_); }
  Wakeup(const Wakeup&) = delete;
  Wakeup& operator=(const Wakeup&) = delete;
  void post() { sem_post(&semaphore_); }
  void wait() {
    while (sem_wait(&semaphore_) != 0 && errno == EINTR) {
    }
  }

 private:
  sem_t semaphore_;
};

enum class LogLevel { kInfo, kWarn, kError };

void write_log(LogLevel level, const std::string& line) {
  switch (level) {
    case LogLevel::kInfo: ROS_INFO("%s", line.c_str()); break;
    case LogLevel::kWarn: ROS_WARN("%s", line.c_str()); break;
    case LogLevel::kError: ROS_ERROR("%s", line.c_str()); break;
  }
}

/// The Path and the trajectory of each new plan, sampled and published on a thread of its own, in the
/// order the plans came, each followed by the status line that reports it; and the node's log lines.
class PlanPublisher {
 public:
  PlanPublisher(ros::Publisher path, ros::Publisher trajectory, ros::Publisher joint_trajectory, ros::Publisher status,
                std::string frame, double period_s, double lean_limit_rad)
      : path_(std::move(path)),
        trajectory_(std::move(trajectory)),
        joint_trajectory_(std::move(joint_trajectory)),
        status_(std::move(status)),
        frame_(std::move(frame)),
        period_s_(period_s),
        lean_limit_rad_(lean_limit_rad),
        thread_([this] { run(); }) {}
  ~PlanPublisher() {
    {
      const std::lock_guard<PiMutex> lock(mutex_);
      stop_ = true;
    }
    wake_.post();
    thread_.join();
  }
  PlanPublisher(const PlanPublisher&) = delete;
  PlanPublisher& operator=(const PlanPublisher&) = delete;

  /// The control step's real-time priority, which this thread takes while it publishes (0: none).
  void set_publish_priority(int priority) { publish_priority_ = priority; }

  /// Queues plan `number` (empty: hold where you are) and the status line to publish after it.
  void publish(PlanCopy plan, long number, std::string status) {
    {
      const std::lock_guard<PiMutex> lock(mutex_);
      queue_.push_back({std::move(plan), number, std::move(status)});
    }
    wake_.post();
  }
  /// Queues a line for the node's log. rosconsole takes locks of its own and writes the line out (a
  /// write may wait for the disk): that is done on this thread, at the normal priority, never in a
  /// control step, under the node's lock or before a step's answer.
  void log(LogLevel level, std::string line) {
    {
      const std::lock_guard<PiMutex> lock(mutex_);
      logs_.push_back({level, std::move(line)});
    }
    wake_.post();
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
      std::optional<Item> item;
      std::deque<std::pair<LogLevel, std::string>> logs;
      {
        wake_.wait();
        const std::lock_guard<PiMutex> lock(mutex_);
        logs.swap(logs_);
        if (queue_.empty() && logs.empty() && stop_) return;  // stopped, and everything queued was sent
        if (!queue_.empty()) item = std::move(queue_.front()), queue_.pop_front();
      }
      for (const auto& [level, line] : logs) write_log(level, line);
      if (!item) continue;  // a wake-up for log lines only
      // The Path first, from a tenth of a second's sampling: a viewer has it before the control-rate
      // trajectory (about 500 samples a second) is sampled and sent. Each is serialized here, not
      // under roscpp's publishing lock (serialized_message.hpp), and sent at the step's priority
      // (the step's answers wait for that lock while this thread holds it: it must not be preempted).
      using flatnav::ros_msgs::serialized;
      const auto path = serialized(flatnav::ros_msgs::path_message(item->plan.sample(kPathPeriod_s), frame_));
      at_publish_priority([&] { path_.publish(path); });
      const std::vector<flatnav::ros_bridge::TrajectoryPoint> samples = item->plan.sample(period_s_);
      const auto table = serialized(flatnav::ros_msgs::trajectory_message(samples, lean_limit_rad_, item->number));
      const auto joints = serialized(flatnav::ros_msgs::joint_trajectory_message(samples, frame_));
      std_msgs::String s;
      s.data = item->status;
      at_publish_priority([&] {
        trajectory_.publish(table);
        joint_trajectory_.publish(joints);
        status_.publish(s);
      });
    }
  }

  /// Runs `publish` on SCHED_FIFO at publish_priority_ (when one is set), then back at the normal priority.
  template <class Publish>
  void at_publish_priority(const Publish& publish) {
    const int priority = publish_priority_.load();
    const sched_param raised{priority}, normal{};
    if (priority > 0) pthread_setschedparam(pthread_self(), SCHED_FIFO, &raised);
    publish();
    if (priority > 0) pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
  }

  static constexpr double kPathPeriod_s = 0.1;
  std::atomic<int> publish_priority_{0};
  ros::Publisher path_, trajectory_, joint_trajectory_, status_;
  std::string frame_;
  double period_s_, lean_limit_rad_;
  PiMutex mutex_;
  Wakeup wake_;
  std::deque<Item> queue_;
  std::deque<std::pair<LogLevel, std::string>> logs_;
  bool stop_ = false;
  std::thread thread_;  // last: started once everything above is constructed
};

/// What the control step sends every step (the feed-forward, the command and cmd_vel) and the status
/// lines, published on a thread of their own. roscpp takes one lock for every publish in the process,
/// and a thread holding it may be preempted: a step that published itself waited for it, for
/// milliseconds at times. A step only queues its answer: a copy into a ring, under a lock that the
/// sending thread holds for a copy too. Should the sender fall a whole ring behind, the oldest
/// answers are dropped (counted): a late feed-forward is worth less than the next one.
class StepPublisher {
 public:
  /// A step's answer: what its messages are made of.
  struct Answer {
    bool tracking = false, stopping = false;
    double lean_command_limit_rad = 0.0;
    flatnav::ros_bridge::TrajectoryPoint reference;
    double t_s = 0.0;
    long plan = 0;
    ros::Time stamp;
    std::chrono::steady_clock::time_point queued;
  };

  StepPublisher(ros::Publisher feedforward, ros::Publisher command, ros::Publisher cmd_vel)
      : feedforward_(std::move(feedforward)),
        command_(std::move(command)),
        cmd_vel_(std::move(cmd_vel)),
        thread_([this] { run(); }) {}
  ~StepPublisher() {
    {
      const std::lock_guard<PiMutex> lock(mutex_);
      stop_ = true;
    }
    wake_.post();
    thread_.join();
  }
  StepPublisher(const StepPublisher&) = delete;
  StepPublisher& operator=(const StepPublisher&) = delete;

  /// Queues a step's answer; never waits for roscpp, never allocates.
  void answer(Answer a) {
    a.queued = std::chrono::steady_clock::now();
    {
      const std::lock_guard<PiMutex> lock(mutex_);
      if (count_ == kSlots) first_ = (first_ + 1) % kSlots, --count_, ++dropped_;
      ring_[(first_ + count_) % kSlots] = a;
      ++count_;
    }
    wake_.post();
  }
  /// Queues a line for `topic` (a status; it allocates, as events are rare).
  void text(ros::Publisher* topic, std::string line) {
    {
      const std::lock_guard<PiMutex> lock(mutex_);
      texts_.push_back({topic, std::move(line)});
    }
    wake_.post();
  }

  /// Sends on SCHED_FIFO at `priority` (the control step's, so that its answers go out as promptly as
  /// it makes them); false, with errno's text in `why`, when that is refused.
  bool set_realtime_priority(int priority, std::string& why) {
    const sched_param param{priority};
    const int error = pthread_setschedparam(thread_.native_handle(), SCHED_FIFO, &param);
    if (error != 0) why = std::strerror(error);
    return error == 0;
  }
  /// Runs this thread on the caller's CPU, and keeps the caller there too; false, with errno's text
  /// in `why`, when that is refused. A step then wakes this thread without an interprocessor
  /// interrupt (on a virtual machine an exit to the host, which held a step for milliseconds at
  /// times); at the step's priority it sends the answer as soon as the step is done.
  bool share_cpu_with_caller(std::string& why) {
    cpu_set_t cpus;
    CPU_ZERO(&cpus);
    CPU_SET(sched_getcpu(), &cpus);
    int error = pthread_setaffinity_np(pthread_self(), sizeof cpus, &cpus);
    if (error == 0) error = pthread_setaffinity_np(thread_.native_handle(), sizeof cpus, &cpus);
    if (error != 0) why = std::strerror(error);
    return error == 0;
  }
  /// Answers dropped so far, and the longest an answer waited to be sent.
  [[nodiscard]] long dropped() const {
    const std::lock_guard<PiMutex> lock(mutex_);
    return dropped_;
  }
  [[nodiscard]] double delay_max_ms() const {
    const std::lock_guard<PiMutex> lock(mutex_);
    return delay_max_ms_;
  }

 private:
  static constexpr std::size_t kSlots = 64;
  struct Text {
    ros::Publisher* topic;
    std::string line;
  };

  void run() {
    for (;;) {
      Answer a;
      std::deque<Text> texts;
      bool have_answer = false;
      {
        wake_.wait();
        const std::lock_guard<PiMutex> lock(mutex_);
        if (count_ == 0 && texts_.empty()) {
          if (stop_) return;  // stopped, and everything queued was sent
          continue;
        }
        texts.swap(texts_);
        if (count_ > 0) a = ring_[first_], first_ = (first_ + 1) % kSlots, --count_, have_answer = true;
      }
      for (Text& t : texts) {
        std_msgs::String s;
        s.data = std::move(t.line);
        t.topic->publish(s);
      }
      if (have_answer) send(a);
    }
  }

  void send(const Answer& a) {
    ControlStep step;
    step.tracking = a.tracking, step.stopping = a.stopping;
    step.lean_command_limit_rad = a.lean_command_limit_rad, step.reference = a.reference;
    feedforward_.publish(flatnav::ros_msgs::feedforward_message(step, a.t_s, a.plan));
    command_.publish(flatnav::ros_msgs::command_message(step, a.stamp));
    cmd_vel_.publish(flatnav::ros_msgs::velocity_message(step));
    const double waited =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a.queued).count();
    const std::lock_guard<PiMutex> lock(mutex_);
    delay_max_ms_ = std::max(delay_max_ms_, waited);
  }

  ros::Publisher feedforward_, command_, cmd_vel_;
  mutable PiMutex mutex_;
  Wakeup wake_;
  std::array<Answer, kSlots> ring_{};
  std::size_t first_ = 0, count_ = 0;
  std::deque<Text> texts_;
  long dropped_ = 0;
  double delay_max_ms_ = 0.0;
  bool stop_ = false;
  std::thread thread_;  // last: started once everything above is constructed
};

using MoveBaseServer = actionlib::ActionServer<move_base_msgs::MoveBaseAction>;

/// What a handler does once it has let go of the node's lock: actionlib's replies, each of which
/// publishes (and waits for roscpp's lock, which threads of normal priority hold too). Declared
/// before the lock, it runs after the lock is released.
class AfterUnlock {
 public:
  AfterUnlock() = default;
  ~AfterUnlock() {
    for (const std::function<void()>& call : calls_) call();
  }
  AfterUnlock(const AfterUnlock&) = delete;
  AfterUnlock& operator=(const AfterUnlock&) = delete;
  void then(std::function<void()> call) { calls_.push_back(std::move(call)); }

 private:
  std::vector<std::function<void()>> calls_;
};

/// The node's lock as the second thread's handlers take it: what the planner retired meanwhile (an
/// old map's world, a navigator whose search still runs) is destroyed after the lock is released,
/// and the search it asked for is woken then (Planner::hold_wakeups), so that a control step never
/// waits for either.
/// It also keeps the longest its holder held the lock in `held_max_ms` (the node's diagnostics: a
/// control step waits that long at worst).
class SlowLock {
 public:
  SlowLock(PiMutex& mutex, Planner& planner, double& held_max_ms)
      : planner_(planner), held_max_ms_(held_max_ms), lock_(mutex), taken_(std::chrono::steady_clock::now()) {}
  ~SlowLock() {
    retired_ = planner_.take_retired();
    const std::function<void()> wakeup = planner_.take_wakeup();
    const double held_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - taken_).count();
    held_max_ms_ = std::max(held_max_ms_, held_ms);
    lock_.unlock();
    if (wakeup) wakeup();  // the search asked for under the lock
  }                        // then retired_ goes, unlocked
  SlowLock(const SlowLock&) = delete;
  SlowLock& operator=(const SlowLock&) = delete;

 private:
  Planner& planner_;
  double& held_max_ms_;
  flatnav::ros_bridge::Retired retired_;  // destroyed after lock_
  std::unique_lock<PiMutex> lock_;
  std::chrono::steady_clock::time_point taken_;
};

/// The move_base action's goal being driven to, if any, and what became of a goal (the control
/// thread finds it, the action thread reports it: goal handles are only touched on that thread).
struct ActionOutcome {
  enum class Kind { kSucceeded, kAborted } kind = Kind::kSucceeded;
  long goal_number = 0;
  std::string text;
};

class PlannerNode {
 public:
  PlannerNode(ros::NodeHandle& nh, ros::NodeHandle& slow_nh, ros::NodeHandle& pnh, std::unique_ptr<Planner> planner,
              std::string frame)
      : planner_(std::move(planner)), frame_(std::move(frame)), slow_nh_(slow_nh) {
    planner_->hold_wakeups();  // every set_goal and use_map is under a SlowLock, which wakes the search
    path_ = nh.advertise<nav_msgs::Path>("flatnav/plan", 1, true);
    trajectory_ = nh.advertise<std_msgs::Float64MultiArray>("flatnav/trajectory", 1, true);
    joint_trajectory_ = nh.advertise<trajectory_msgs::MultiDOFJointTrajectory>("flatnav/joint_trajectory", 1, true);
    feedforward_ = nh.advertise<std_msgs::Float64MultiArray>("flatnav/feedforward", 10);
    command_ = nh.advertise<sensor_msgs::JointState>("flatnav/command", 10);
    cmd_vel_ = nh.advertise<geometry_msgs::Twist>("cmd_vel", 10);
    status_ = nh.advertise<std_msgs::String>("flatnav/status", 10, true);
    status_history_ = nh.advertise<std_msgs::String>("flatnav/status_history", 1, true);
    step_times_ = nh.advertise<std_msgs::String>("flatnav/step_times", 1);
    diagnostics_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 1);
    obstacle_map_ = nh.advertise<nav_msgs::OccupancyGrid>("flatnav/obstacles", 1, true);
    step_publisher_ = std::make_unique<StepPublisher>(feedforward_, command_, cmd_vel_);
    publisher_ = std::make_unique<PlanPublisher>(path_, trajectory_, joint_trajectory_, status_, frame_,
                                                 planner_->control_period_s(), planner_->lean_limit_rad());
    map_ = slow_nh.subscribe("map", 1, &PlannerNode::on_map, this);
    goal_ = slow_nh.subscribe("move_base_simple/goal", 1, &PlannerNode::on_simple_goal, this);
    scan_ = slow_nh.subscribe("scan", 2, &PlannerNode::on_scan, this);
    odom_ = nh.subscribe("odom", 50, &PlannerNode::on_odom, this, ros::TransportHints().tcpNoDelay());
    action_ = std::make_unique<MoveBaseServer>(
        slow_nh, "move_base", [this](MoveBaseServer::GoalHandle g) { on_action_goal(std::move(g)); },
        [this](MoveBaseServer::GoalHandle g) { on_action_cancel(std::move(g)); }, false);
    action_->start();
    report_ = slow_nh.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { report(); });
    feedback_ =
        slow_nh.createWallTimer(ros::WallDuration(0.1), [this](const ros::WallTimerEvent&) { action_feedback(); });
    (void)pnh;
  }

  /// The step's answers sent at the control step's real-time priority (see StepPublisher).
  bool answer_at_priority(int priority, std::string& why) {
    publisher_->set_publish_priority(priority);
    return step_publisher_->set_realtime_priority(priority, why) && step_publisher_->share_cpu_with_caller(why);
  }

 private:
  // ---- Maps and goals (the second spinner's thread).

  void on_map(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
    if (!frame_ok(msg->header.frame_id, "map")) return;
    flatnav::ros_bridge::GridData grid;
    // The clearance field and the footprint grids are built here, outside the lock: control steps go on.
    flatnav::ros_bridge::PreparedMap prepared;
    const bool unrotated = flatnav::ros_msgs::grid_from_message(*msg, grid);
    std::unique_ptr<flatnav::ros_bridge::ObstacleLayer> layer;
    if (unrotated) {
      prepared = planner_->prepare_map(grid);
      layer = std::make_unique<flatnav::ros_bridge::ObstacleLayer>(grid);  // a new map: nothing seen yet
      // Worlds of the layer, built and let go now: with the memory kept mapped (lock_memory), the
      // obstacles' worlds then reuse their pages and are all as quick to build. Two at once: a
      // pending world and a new one may be alive beside the one followed.
      if (prepared.problem().empty()) {
        flatnav::ros_bridge::PreparedMap first = planner_->prepare_map(*layer);
        flatnav::ros_bridge::PreparedMap second = planner_->prepare_map(*layer);
      }
    }
    // What the new map replaces holds whole worlds: destroyed after the lock.
    std::unique_ptr<flatnav::ros_bridge::PreparedMap> replaced;
    std::unique_ptr<flatnav::ros_bridge::ObstacleLayer> replaced_layer;
    const SlowLock lock(mutex_, *planner_, held_max_ms_.map);
    const bool had_plan = planner_->has_plan();
    const std::string why = unrotated
                                ? planner_->use_map(std::move(prepared), measured_, t_s_)
                                : std::string("the map is rotated (its origin's orientation is not the identity)");
    if (!why.empty()) {
      log(LogLevel::kError, "flatnav_planner: map rejected: %s", why.c_str());
      publish_status("map rejected: " + why);
      return;
    }
    log(LogLevel::kInfo, "flatnav_planner: map %d x %d at %.3f m", msg->info.width, msg->info.height,
        msg->info.resolution);
    publish_status("map ok");
    replaced_layer = std::move(layer_), layer_ = std::move(layer);
    replaced = std::move(pending_map_);
    if (had_plan && !planner_->has_plan()) {
      log(LogLevel::kError, "flatnav_planner: the goal has no plan on the new map");
      publish_hold("new map: no plan for the goal: holding");
      outcome_of_action_goal(ActionOutcome::Kind::kAborted, "no plan for the goal on the new map");
    }
  }

  // ---- Obstacles seen by a laser (the second spinner's thread, which alone touches the layer).

  /// Marks and clears the obstacle layer; when it changed, builds the map with its obstacles outside
  /// the lock. A plan it blocks is planned again on it at once; otherwise it waits as the pending map,
  /// taken at the next goal or when a later scan finds the plan blocked.
  void on_scan(const sensor_msgs::LaserScan::ConstPtr& msg) {
    if (!layer_) return;
    const auto received = std::chrono::steady_clock::now();
    double x = 0.0, y = 0.0, yaw = 0.0;
    if (!sensor_pose(msg->header, x, y, yaw)) return;
    const flatnav::ros_bridge::ScanGeometry geometry{msg->angle_min, msg->angle_increment, msg->range_min,
                                                     msg->range_max};
    layer_changed_ = layer_->integrate(x, y, yaw, geometry, msg->ranges) || layer_changed_;
    // The map is built again for a change at most every kLayerPeriod (its footprint grids and tables
    // take milliseconds); a change after a quiet spell, an obstacle that appears, is taken at once.
    if (!layer_changed_ || received < next_layer_build_) return;
    layer_changed_ = false;
    next_layer_build_ = received + kLayerPeriod;
    const flatnav::ros_bridge::GridData seen = layer_->combined();
    obstacle_map_.publish(flatnav::ros_msgs::serialized(flatnav::ros_msgs::grid_message(seen, frame_)));
    flatnav::ros_bridge::PreparedMap prepared = planner_->prepare_map(*layer_);
    PlanCopy followed;
    double t_s = 0.0;
    {
      const SlowLock lock(mutex_, *planner_, held_max_ms_.scan);
      followed = planner_->current_plan(), t_s = t_s_;
    }
    // Checked outside the lock (it runs the continuous collision checks of the whole plan).
    const bool blocked = Planner::plan_blocked(followed, prepared, t_s);
    std::unique_ptr<flatnav::ros_bridge::PreparedMap> replaced;  // a whole world: destroyed after the lock
    const SlowLock lock(mutex_, *planner_, held_max_ms_.scan);
    replaced = std::move(pending_map_);
    if (!followed.empty() && !blocked) {
      pending_map_ = std::make_unique<flatnav::ros_bridge::PreparedMap>(std::move(prepared));
      return;
    }
    const bool had_plan = planner_->has_plan();
    const std::string why = planner_->use_map(std::move(prepared), measured_, t_s_);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - received).count();
    if (!why.empty()) {
      log(LogLevel::kError, "flatnav_planner: the map with the scan's obstacles is refused: %s", why.c_str());
      return;
    }
    if (had_plan) {
      log(LogLevel::kWarn, "flatnav_planner: an obstacle on the plan (%ld cells seen): planning again",
          layer_->marked_cells());
      publish_status("obstacle on the plan: planning again", ms);
      obstacle_scan_ = received;  // the plan that answers it reports the time from this scan
    }
  }

  /// The scanner's place and heading in the planning frame, through tf at the scan's stamp (waited
  /// for up to 0.1 s); false, reported once per frame, when tf has none.
  bool sensor_pose(const std_msgs::Header& header, double& x, double& y, double& yaw) {
    const std::string frame = header.frame_id.empty() ? frame_ : header.frame_id;
    if (frame == frame_) return x = 0.0, y = 0.0, yaw = 0.0, true;
    geometry_msgs::TransformStamped t;
    bool placed = false;
    try {
      // At the scan's own stamp, never an older pose: a moving robot's scan placed where it was a
      // tenth of a second earlier would mark walls in free space. The transform may come just after
      // the scan, so it is waited for a little (this thread is not the control step's).
      placed = tf_.canTransform(frame_, frame, header.stamp, ros::Duration(0.1));
      if (placed) t = tf_.lookupTransform(frame_, frame, header.stamp);
    } catch (const tf2::TransformException&) {
      placed = false;
    }
    if (!placed) {
      if (unplaced_scan_frames_.insert(frame).second) {
        log(LogLevel::kError, "flatnav_planner: a scan in frame '%s' ignored: no transform to '%s' at its stamp",
            frame.c_str(), frame_.c_str());
        const SlowLock lock(mutex_, *planner_, held_max_ms_.scan);
        publish_status("scan ignored: no transform from '" + frame + "' to '" + frame_ + "' at its stamp");
      }
      return false;
    }
    const geometry_msgs::Quaternion& q = t.transform.rotation;
    x = t.transform.translation.x, y = t.transform.translation.y;
    yaw = flatnav::ros_bridge::yaw_of_quaternion(q.w, q.x, q.y, q.z);
    return true;
  }

  void on_simple_goal(const geometry_msgs::PoseStamped::ConstPtr& msg) {
    double x = 0.0, y = 0.0;
    if (!goal_in_planning_frame(*msg, x, y)) return;
    AfterUnlock after;
    const SlowLock lock(mutex_, *planner_, held_max_ms_.goal);
    end_action_goal_locked("preempted by a goal on move_base_simple/goal", after);
    set_goal_locked(x, y);
  }

  void on_action_goal(MoveBaseServer::GoalHandle handle) {
    double x = 0.0, y = 0.0;
    const geometry_msgs::PoseStamped pose = handle.getGoal()->target_pose;
    if (!goal_in_planning_frame(pose, x, y)) {
      handle.setRejected(move_base_msgs::MoveBaseResult(), last_goal_problem_);
      return;
    }
    AfterUnlock after;
    const SlowLock lock(mutex_, *planner_, held_max_ms_.goal);
    end_action_goal_locked("preempted by a new goal", after);
    after.then([handle]() mutable { handle.setAccepted("planning"); });
    const std::string why = set_goal_locked(x, y);
    if (!why.empty()) {
      after.then([handle, why]() mutable { handle.setAborted(move_base_msgs::MoveBaseResult(), why); });
      return;
    }
    action_goal_ = handle;
    action_goal_number_ = ++action_goals_;
  }

  void on_action_cancel(MoveBaseServer::GoalHandle handle) {
    AfterUnlock after;
    const SlowLock lock(mutex_, *planner_, held_max_ms_.cancel);
    if (!action_goal_ || !(*action_goal_ == handle)) {
      after.then([handle]() mutable {
        handle.setCanceled(move_base_msgs::MoveBaseResult(), "cancelled before it was driven to");
      });
      return;
    }
    const std::string why = planner_->stop(t_s_, measured_);
    if (why.empty()) {
      publish_plan(planner_current_plan(), "stop ok (cancelled)", -1.0);
      log(LogLevel::kInfo, "flatnav_planner: goal cancelled: braking to a stop");
    } else {
      log(LogLevel::kError, "flatnav_planner: goal cancelled, but %s", why.c_str());
    }
    end_action_goal_locked(why.empty() ? "cancelled: braking to a stop" : "cancelled: " + why, after);
  }

  /// Sets the goal; empty when asked for (the answer comes in a later step), else why not.
  std::string set_goal_locked(double x, double y) {
    if (!have_odom_) {
      log(LogLevel::kError, "flatnav_planner: goal ignored: no odometry yet");
      publish_status("goal ignored: no odometry yet");
      return "no odometry yet";
    }
    if (pending_map_) {  // what the laser has seen since the plan was made
      const std::string refused = planner_->use_map(std::move(*pending_map_), measured_, t_s_);
      if (!refused.empty())
        log(LogLevel::kError, "flatnav_planner: the map with the scan's obstacles is refused: %s", refused.c_str());
      pending_map_.reset();
    }
    const bool had_plan = planner_->has_plan();
    const std::string why = planner_->set_goal(x, y, measured_, t_s_);
    if (!why.empty()) {
      log(LogLevel::kError, "flatnav_planner: goal (%g, %g) rejected: %s", x, y, why.c_str());
      publish_status("goal rejected: " + why);
      if (had_plan && !planner_->has_plan()) publish_hold("no plan: holding");
      return why;
    }
    log(LogLevel::kInfo, "flatnav_planner: planning to (%g, %g)", x, y);
    publish_status("planning");
    return {};
  }

  /// The goal's position in the planning frame, through tf for another frame; false (logged and
  /// reported) when tf cannot place it. Its orientation is ignored, and said so once.
  bool goal_in_planning_frame(const geometry_msgs::PoseStamped& goal, double& x, double& y) {
    const std::string& frame = goal.header.frame_id;
    x = goal.pose.position.x, y = goal.pose.position.y;
    const geometry_msgs::Quaternion& q = goal.pose.orientation;
    if (!yaw_reported_ && std::abs(flatnav::ros_bridge::yaw_of_quaternion(q.w, q.x, q.y, q.z)) > 1e-6) {
      log(LogLevel::kWarn,
          "flatnav_planner: a goal's orientation is ignored: the ballbot has no heading to plan (said once)");
      yaw_reported_ = true;
    }
    if (frame.empty() || frame == frame_) return true;
    geometry_msgs::TransformStamped t;
    try {
      t = tf_.lookupTransform(frame_, frame, ros::Time(0));
    } catch (const tf2::TransformException&) {
      last_goal_problem_ = "goal ignored: no transform from '" + frame + "' to '" + frame_ + "'";
      log(LogLevel::kError, "flatnav_planner: %s", last_goal_problem_.c_str());
      std::lock_guard<PiMutex> lock(mutex_);
      publish_status(last_goal_problem_);
      return false;
    }
    const geometry_msgs::Quaternion& r = t.transform.rotation;
    PlanarStateData at;  // the goal as a state at rest, moved into the planning frame as odometry is
    at.x_m = x, at.y_m = y;
    at = flatnav::ros_bridge::in_parent_frame(at, t.transform.translation.x, t.transform.translation.y,
                                              flatnav::ros_bridge::yaw_of_quaternion(r.w, r.x, r.y, r.z));
    x = at.x_m, y = at.y_m;
    return true;
  }

  /// Ends the move_base goal being driven to, if any, cancelled or preempted (both end as actionlib's
  /// PREEMPTED, with the reason), once the lock is released.
  void end_action_goal_locked(const std::string& text, AfterUnlock& after) {
    if (!action_goal_) return;
    after.then(
        [handle = *action_goal_, text]() mutable { handle.setCanceled(move_base_msgs::MoveBaseResult(), text); });
    action_goal_.reset();
    action_goal_number_ = 0;
  }

  /// The control thread's finding about the action's goal, reported on the action thread.
  void outcome_of_action_goal(ActionOutcome::Kind kind, const std::string& text) {
    if (!action_goal_number_) return;
    outcomes_.push_back({kind, action_goal_number_, text});
  }

  /// Ends the goal the control step saw end, or sends its feedback. What is read is read under the
  /// lock; actionlib publishes after it (a publish waits for roscpp's own lock: the step must not
  /// wait behind that). The goal handle itself is only touched on this thread.
  void action_feedback() {
    std::vector<ActionOutcome> outcomes;
    std::optional<MoveBaseServer::GoalHandle> ended;
    std::optional<ActionOutcome> outcome;
    std::optional<move_base_msgs::MoveBaseFeedback> feedback;
    {
      const SlowLock lock(mutex_, *planner_, held_max_ms_.feedback);
      outcomes.swap(outcomes_);
      for (const ActionOutcome& o : outcomes) {
        if (!action_goal_ || o.goal_number != action_goal_number_) continue;  // a goal since replaced
        ended = action_goal_, outcome = o;
        action_goal_.reset();
        action_goal_number_ = 0;
      }
      if (action_goal_ && have_odom_) {
        feedback.emplace();
        feedback->base_position.header.frame_id = frame_;
        feedback->base_position.header.stamp = ros::Time(std::max(0.0, t_s_));
        feedback->base_position.pose.position.x = measured_.x_m;
        feedback->base_position.pose.position.y = measured_.y_m;
        feedback->base_position.pose.orientation.w = 1.0;
      }
    }
    if (ended && outcome->kind == ActionOutcome::Kind::kSucceeded)
      ended->setSucceeded(move_base_msgs::MoveBaseResult(), outcome->text);
    else if (ended)
      ended->setAborted(move_base_msgs::MoveBaseResult(), outcome->text);
    if (feedback && action_goal_) action_goal_->publishFeedback(*feedback);
  }

  // ---- The control step (the main thread).

  void on_odom(const nav_msgs::Odometry::ConstPtr& msg) {
    const auto begin = std::chrono::steady_clock::now();
    PlanarStateData m = flatnav::ros_msgs::state_from_odometry(*msg);
    const std::string& frame = msg->header.frame_id;
    if (!frame.empty() && frame != frame_ && flatnav::ros_bridge::finite(m) &&
        !to_planning_frame(frame, msg->header.stamp, m)) {
      if (untransformed_log_.ready())
        log(LogLevel::kError, "flatnav_planner: odometry in frame '%s' ignored: no transform to '%s'", frame.c_str(),
            frame_.c_str());
      std::lock_guard<PiMutex> lock(mutex_);
      if (untransformed_frames_.insert(frame).second)
        publish_status("odometry ignored: no transform from '" + frame + "' to '" + frame_ + "'");
      answer_refused(msg->header.stamp);
      return;
    }
    std::lock_guard<PiMutex> lock(mutex_);
    StepSections sections;
    sections.lock_wait_ms = since_ms(begin);
    lock_wait_max_ms_ = std::max(lock_wait_max_ms_, sections.lock_wait_ms);
    if (!flatnav::ros_bridge::finite(m)) {
      if (bad_odometry_log_.ready())
        log(LogLevel::kError,
            "flatnav_planner: odometry with a value that is not finite (or not a unit quaternion): ignored");
      if (!bad_odometry_reported_) publish_status("odometry ignored: a value is not finite");
      bad_odometry_reported_ = true;
      answer_refused(msg->header.stamp);
      return;
    }
    if (!have_odom_) publish_status("odometry ok");
    measured_ = m, t_s_ = msg->header.stamp.toSec(), have_odom_ = true;
    const auto stepped = std::chrono::steady_clock::now();
    ControlStep step = planner_->step(t_s_, m);
    sections.navigator_ms = since_ms(stepped);
    navigator_times_ms_.add(sections.navigator_ms);
    const auto answered = std::chrono::steady_clock::now();
    sections.kind = step.new_plan         ? "a new plan"
                    : step.dropped_plan   ? "a dropped plan"
                    : !step.event.empty() ? "an event"
                                          : "none";
    if (step.new_plan) {
      publish_plan(std::move(step.plan), step.event, step.event_ms);
      if (obstacle_scan_) {
        const auto since_scan = std::chrono::steady_clock::now() - *obstacle_scan_;
        publish_status("plan round the obstacle followed (ms from its scan)",
                       std::chrono::duration<double, std::milli>(since_scan).count());
        obstacle_scan_.reset();
      }
    } else if (step.dropped_plan) {
      log(LogLevel::kError, "flatnav_planner: %s", step.event.c_str());
      publish_status("goal rejected: " + step.event);
      publish_hold("no plan: holding");
      outcome_of_action_goal(ActionOutcome::Kind::kAborted, step.event);
    } else if (!step.event.empty()) {
      publish_status(step.event, step.event_ms);
      if (step.event.rfind("goal rejected", 0) == 0) outcome_of_action_goal(ActionOutcome::Kind::kAborted, step.event);
    }
    const auto queued = std::chrono::steady_clock::now();
    sections.events_ms = since_ms(answered);
    StepPublisher::Answer answer;
    answer.tracking = step.tracking, answer.stopping = step.stopping;
    answer.lean_command_limit_rad = step.lean_command_limit_rad, answer.reference = step.reference;
    answer.t_s = t_s_, answer.plan = step.tracking ? plan_number_ : 0, answer.stamp = msg->header.stamp;
    step_publisher_->answer(answer);
    if (step.arrived && !arrived_) {
      publish_status("arrived");
      outcome_of_action_goal(ActionOutcome::Kind::kSucceeded, "arrived");
    }
    arrived_ = step.arrived;
    sections.answer_ms = since_ms(queued);
    publish_max_ms_ = std::max(publish_max_ms_, since_ms(answered));
    sections.total_ms = since_ms(begin);
    step_times_ms_.add(sections.total_ms);
    if (sections.total_ms > worst_step_.total_ms) worst_step_ = sections;
  }

  /// Where the slowest control step spent its time, and what it handled (diagnostics).
  struct StepSections {
    double total_ms = 0.0, lock_wait_ms = 0.0, navigator_ms = 0.0, events_ms = 0.0, answer_ms = 0.0;
    const char* kind = "none";  // the navigator's answer: a new plan, an event, ...
  };

  static double since_ms(std::chrono::steady_clock::time_point from) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - from).count();
  }

  /// Refused odometry is answered all the same (not tracking), so that a simulation in lockstep does
  /// not wait on it.
  void answer_refused(const ros::Time& stamp) {
    StepPublisher::Answer answer;
    answer.t_s = stamp.toSec(), answer.stamp = stamp;
    step_publisher_->answer(answer);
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
    log(LogLevel::kError, "flatnav_planner: %s in frame '%s' ignored: this node plans in '%s'", what, frame.c_str(),
        frame_.c_str());
    std::lock_guard<PiMutex> lock(mutex_);
    publish_status(std::string(what) + " ignored: frame '" + frame + "' is not '" + frame_ + "'");
    return false;
  }

  PlanCopy planner_current_plan() { return planner_->current_plan(); }

  /// A log line, which the publishing thread writes out (see PlanPublisher::log).
  template <class... Args>
  void log(LogLevel level, const char* format, Args... args) {
    publisher_->log(level, printed(format, args...));
  }

  // ---- Publishing (callers hold the mutex).

  /// A new plan: its Path and trajectories go out on the publishing thread, then the status line.
  void publish_plan(PlanCopy plan, const std::string& event, double ms) {
    ++plan_number_;
    const std::string status = status_json(event, ms);
    remember_status(status);
    publisher_->publish(std::move(plan), plan_number_, status);
    if (event.rfind("plan ok", 0) == 0) log(LogLevel::kInfo, "flatnav_planner: %s in %.1f ms", event.c_str(), ms);
    if (ms >= 0.0) last_planning_ms_ = ms;
  }

  // The plan was dropped (a new goal or map without one): an empty Path and trajectory, hold.
  void publish_hold(const std::string& event) {
    ++plan_number_;
    const std::string status = status_json(event, -1.0);
    remember_status(status);
    publisher_->publish(PlanCopy{}, plan_number_, status);
  }

  /// A status line, sent by the step publisher's thread (as every status here is: a control step
  /// that reports an event does not publish itself).
  void publish_status(const std::string& event, double ms = -1.0) {
    std::string line = status_json(event, ms);
    remember_status(line);
    step_publisher_->text(&status_, std::move(line));
  }

  /// The last kHistory status lines, latched on flatnav/status_history as a JSON array (oldest first),
  /// so that a subscriber that comes late reads what happened.
  void remember_status(const std::string& line) {
    history_.push_back(line);
    while (history_.size() > kHistory) history_.pop_front();
    last_event_ = line;
    std::string all = "[";
    for (std::size_t i = 0; i < history_.size(); ++i) all += (i ? ", " : "") + history_[i];
    all += "]";
    step_publisher_->text(&status_history_, std::move(all));
  }

  // ---- Health (the second spinner's thread, once a second).

  void report() {
    std::optional<std_msgs::String> times;
    diagnostic_msgs::DiagnosticArray health;
    {
      const SlowLock lock(mutex_, *planner_, held_max_ms_.report);
      times = step_times_message();
      health = diagnostics();
    }
    // Published after the lock: a publish waits for roscpp's own lock, and the step must not wait behind it.
    if (times) step_times_.publish(*times);
    diagnostics_.publish(health);
  }

  std::optional<std_msgs::String> step_times_message() {
    const StepTimes& t = step_times_ms_;
    const StepTimes& n = navigator_times_ms_;
    if (t.calls > 0) {
      const double p50 = t.percentile_ms(0.5), p99 = t.percentile_ms(0.99), p999 = t.percentile_ms(0.999);
      if (step_log_.ready())
        log(LogLevel::kInfo,
            "flatnav_planner: control step %ld calls, median %.3f ms, p99 %.3f ms, p99.9 %.3f ms, max %.3f ms", t.calls,
            p50, p99, p999, t.max_ms);
      char text[320];
      std::snprintf(text, sizeof text,
                    "{\"calls\": %ld, \"p50_ms\": %.4f, \"p99_ms\": %.4f, \"p999_ms\": %.4f, \"max_ms\": %.4f, "
                    "\"navigator_p999_ms\": %.4f, \"navigator_max_ms\": %.4f}",
                    t.calls, p50, p99, p999, t.max_ms, n.calls ? n.percentile_ms(0.999) : 0.0, n.max_ms);
      std_msgs::String s;
      s.data = text;
      return s;
    }
    return std::nullopt;
  }

  diagnostic_msgs::DiagnosticArray diagnostics() const {
    diagnostic_msgs::DiagnosticStatus status;
    status.name = "flatnav_planner: navigation";
    status.hardware_id = "ballbot";
    const bool failed = last_event_.find("rejected") != std::string::npos ||
                        last_event_.find("no plan") != std::string::npos ||
                        last_event_.find("ignored") != std::string::npos;
    status.level = !have_odom_ ? diagnostic_msgs::DiagnosticStatus::WARN
                   : failed    ? diagnostic_msgs::DiagnosticStatus::ERROR
                               : diagnostic_msgs::DiagnosticStatus::OK;
    status.message = !have_odom_           ? "no odometry yet"
                     : last_event_.empty() ? "waiting for a map and a goal"
                                           : last_event_;
    auto value = [&](const std::string& key, const std::string& v) {
      diagnostic_msgs::KeyValue kv;
      kv.key = key, kv.value = v;
      status.values.push_back(kv);
    };
    auto number = [](double v) {
      char text[32];
      std::snprintf(text, sizeof text, "%.4f", v);
      return std::string(text);
    };
    double gx = 0.0, gy = 0.0;
    const bool has_goal = planner_->goal(gx, gy);
    value("last_event", last_event_);
    value("goal", has_goal ? number(gx) + ", " + number(gy) : "none");
    value("distance_left_m", has_goal ? number(std::hypot(gx - measured_.x_m, gy - measured_.y_m)) : "");
    value("has_plan", planner_->has_plan() ? "true" : "false");
    value("last_planning_ms", number(last_planning_ms_));
    value("control_steps", std::to_string(step_times_ms_.calls));
    value("control_step_p99_ms", number(step_times_ms_.calls ? step_times_ms_.percentile_ms(0.99) : 0.0));
    value("control_step_max_ms", number(step_times_ms_.max_ms));
    value("navigator_step_max_ms", number(navigator_times_ms_.max_ms));
    value("control_lock_wait_max_ms", number(lock_wait_max_ms_));
    value("control_publish_max_ms", number(publish_max_ms_));
    {
      const StepSections& w = worst_step_;
      char text[200];
      std::snprintf(text, sizeof text, "%.3f ms: lock wait %.3f, navigator %.3f, events %.3f (%s), answer queued %.3f",
                    w.total_ms, w.lock_wait_ms, w.navigator_ms, w.events_ms, w.kind, w.answer_ms);
      value("control_slowest_step", text);
      const LockHolds& h = held_max_ms_;
      std::snprintf(text, sizeof text, "map %.3f, scan %.3f, goal %.3f, cancel %.3f, feedback %.3f, report %.3f", h.map,
                    h.scan, h.goal, h.cancel, h.feedback, h.report);
      value("lock_held_max_ms", text);
    }
    value("answers_dropped", std::to_string(step_publisher_->dropped()));
    value("answer_send_delay_max_ms", number(step_publisher_->delay_max_ms()));
    value("obstacle_cells", std::to_string(layer_ ? layer_->marked_cells() : 0));  // seen by the laser, not in the map
    diagnostic_msgs::DiagnosticArray array;
    array.header.stamp = ros::Time::now();
    array.status.push_back(status);
    return array;
  }

  static constexpr std::size_t kHistory = 50;
  std::unique_ptr<Planner> planner_;
  std::string frame_;
  ros::NodeHandle slow_nh_;
  PiMutex mutex_;  // the planner and everything below that two threads touch
  ros::Publisher path_, trajectory_, joint_trajectory_, feedforward_, command_, cmd_vel_, status_, status_history_,
      step_times_, diagnostics_, obstacle_map_;
  ros::Subscriber map_, goal_, odom_, scan_;
  std::unique_ptr<flatnav::ros_bridge::ObstacleLayer> layer_;      // the second thread's only
  std::unique_ptr<flatnav::ros_bridge::PreparedMap> pending_map_;  // under the mutex
  std::set<std::string> unplaced_scan_frames_;
  static constexpr std::chrono::milliseconds kLayerPeriod{200};
  bool layer_changed_ = false;
  /// When the last scan that found the plan blocked came (its answer not yet followed).
  std::optional<std::chrono::steady_clock::time_point> obstacle_scan_;
  std::chrono::steady_clock::time_point next_layer_build_{};
  ros::WallTimer report_, feedback_;
  PlanarStateData measured_;
  double t_s_ = 0.0, last_planning_ms_ = 0.0;
  bool have_odom_ = false, arrived_ = false, bad_odometry_reported_ = false, yaw_reported_ = false;
  std::string last_goal_problem_, last_event_;
  std::deque<std::string> history_;
  std::set<std::string> untransformed_frames_;  // reported once each (tf may also lag at start-up)
  WallThrottle untransformed_log_, bad_odometry_log_;
  WallThrottle step_log_{std::chrono::seconds(10)};  // the step times: a log line every 10 s
  tf2_ros::Buffer tf_;
  tf2_ros::TransformListener tf_listener_{tf_};
  long plan_number_ = 0;  // of the latest trajectory sent
  StepTimes step_times_ms_;
  StepTimes navigator_times_ms_;   // the navigator's own share of each step (the rest is ROS: tf, messages)
  double lock_wait_max_ms_ = 0.0;  // of a step, waiting for the node's lock
  double publish_max_ms_ = 0.0;    // of a step, publishing its answers
  StepSections worst_step_;
  struct LockHolds {  // per handler of the second thread: the longest it held the node's lock, ms
    double map = 0.0, scan = 0.0, goal = 0.0, cancel = 0.0, feedback = 0.0, report = 0.0;
  } held_max_ms_;
  std::unique_ptr<MoveBaseServer> action_;
  std::optional<MoveBaseServer::GoalHandle> action_goal_;
  long action_goal_number_ = 0, action_goals_ = 0;
  std::vector<ActionOutcome> outcomes_;
  std::unique_ptr<StepPublisher> step_publisher_;  // stopped (its queue sent) before the publishers go
  std::unique_ptr<PlanPublisher> publisher_;       // last: stopped (its queue sent) first
};

}  // namespace

/// Memory as a real-time process keeps it: what the allocator frees stays mapped for the next
/// allocation (no trimming, no allocation of its own mapping), and every page, present and future, is
/// locked in. A new world's allocations then reuse the last one's pages instead of faulting in fresh
/// ones, and no control step waits for a page. Locking needs CAP_IPC_LOCK or a large enough
/// RLIMIT_MEMLOCK; without, the node warns and runs with the allocator's settings alone.
void keep_memory_mapped() {
  mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
  mallopt(M_MMAP_MAX, 0);
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    ROS_WARN("flatnav_planner: lock_memory: mlockall refused (%s): pages may still be faulted in during steps",
             std::strerror(errno));
}

int main(int argc, char** argv) {
  ros::init(argc, argv, "flatnav_planner");
  ros::NodeHandle nh, pnh("~");
  flatnav::ros_bridge::PlannerConfig config;
  pnh.param<std::string>("robot", config.robot_yaml, "");
  pnh.param<std::string>("primitives", config.primitives_yaml, "");
  pnh.param("time_budget_ms", config.time_budget_ms, config.time_budget_ms);
  pnh.param("tracking_margin_m", config.tracking_margin_m, config.tracking_margin_m);
  pnh.param("search_horizon_s", config.search_horizon_s, config.search_horizon_s);
  pnh.param("moving_search_budget_ms", config.moving_search_budget_ms, config.moving_search_budget_ms);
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
  bool lock_memory = true;
  pnh.param("lock_memory", lock_memory, true);
  if (lock_memory) keep_memory_mapped();
  // Maps, goals, the action and the health reports on a queue and a thread of their own (started
  // before the main thread may go to SCHED_FIFO, so it keeps the normal priority).
  ros::CallbackQueue slow_queue;
  ros::NodeHandle slow_nh;
  slow_nh.setCallbackQueue(&slow_queue);
  PlannerNode node(nh, slow_nh, pnh, std::move(planner), frame);
  ros::AsyncSpinner slow_spinner(1, &slow_queue);
  slow_spinner.start();
  // Its thread too is started before the main thread takes a real-time priority and its CPU (a
  // thread inherits both): its calls to the master must not run at the step's priority on the step's CPU.
  const flatnav::ros_nodes::MasterWatch master;
  if (realtime_priority > 0) {
    // The callbacks (the control step) run on this thread: on SCHED_FIFO nothing of normal priority
    // preempts a step. The threads the node starts (searches, publishing) set themselves back to normal.
    const sched_param param{realtime_priority};
    const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    std::string why;
    if (error != 0)
      ROS_ERROR("flatnav_planner: realtime_priority %d refused: %s", realtime_priority, std::strerror(error));
    else if (!node.answer_at_priority(realtime_priority, why))
      ROS_ERROR("flatnav_planner: realtime_priority %d refused for the answers' thread: %s", realtime_priority,
                why.c_str());
    else
      ROS_INFO("flatnav_planner: control step and its answers on SCHED_FIFO at priority %d", realtime_priority);
  }
  ros::spin();
  return master.exit_code();
}
