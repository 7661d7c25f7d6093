#pragma once
// A ROS 1 master that restarts forgets every node, and roscpp never registers again: the node's
// topics are then unknown to the new master. MasterWatch notices it from its own thread (never the
// callbacks'): once a master answers that no longer knows this node, it logs why and shuts the node
// down, so that main returns kExitMasterRestarted and roslaunch's respawn="true" starts the node
// again, registered with the new master. While no master answers, it waits.
#include <ros/master.h>
#include <ros/ros.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace flatnav::ros_nodes {

/// main's exit code when the master restarted under the node.
inline constexpr int kExitMasterRestarted = 3;

class MasterWatch {
 public:
  /// Checks every period_s (wall clock) from a thread of its own, until destroyed.
  explicit MasterWatch(double period_s = 1.0) : period_(std::chrono::duration<double>(period_s)) {
    thread_ = std::thread([this] { watch(); });
  }
  MasterWatch(const MasterWatch&) = delete;
  MasterWatch& operator=(const MasterWatch&) = delete;
  ~MasterWatch() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }

  /// Whether the node was shut down because the master no longer knew it.
  [[nodiscard]] bool master_restarted() const { return restarted_.load(); }
  /// main's exit code: kExitMasterRestarted after a restart, else 0.
  [[nodiscard]] int exit_code() const { return master_restarted() ? kExitMasterRestarted : 0; }

 private:
  void watch() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!wake_.wait_for(lock, period_, [this] { return done_; })) {
      lock.unlock();
      // Checked again after the lookup: a master that died meanwhile has not forgotten the node.
      const bool forgotten = ros::master::check() && !known_to_master() && ros::master::check();
      lock.lock();
      if (!forgotten || done_) continue;
      restarted_ = true;
      ROS_FATAL(
          "%s: the ROS master restarted and no longer knows this node; exiting (code %d) so that "
          "roslaunch's respawn starts it again",
          ros::this_node::getName().c_str(), kExitMasterRestarted);
      ros::requestShutdown();
      return;
    }
  }

  /// The master's lookupNode for this node's own name: false once the master has forgotten it.
  static bool known_to_master() {
    XmlRpc::XmlRpcValue args, result, payload;
    args[0] = ros::this_node::getName();
    args[1] = ros::this_node::getName();
    return ros::master::execute("lookupNode", args, result, payload, false);
  }

  std::chrono::duration<double> period_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  std::atomic<bool> restarted_{false};
  std::thread thread_;
};

}  // namespace flatnav::ros_nodes
